//! The optimisers of the workspace as a plain choice: what `skyfront plan`, `skyfront bench`
//! and `skyfront optimize` take as `--algorithm`, and what a plan configuration names.

/// Which optimiser to run: one name per optimiser, the same everywhere (`bb-cmopso`, `nsga2`).
///
/// With the `serde` feature it is written as its [`name`](AlgorithmKind::name); with the
/// `clap` feature it is a `clap::ValueEnum` of the same names (its help in plain text).
///
/// ```
/// use skyfront_moo::AlgorithmKind;
/// assert_eq!(AlgorithmKind::BbCmopso.name(), "bb-cmopso");
/// assert_eq!(AlgorithmKind::Nsga2.to_string(), "nsga2");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum AlgorithmKind {
    /// The paper's BB-CMOPSO (Section 5): [`crate::bbcmopso::BbCmopso`].
    #[default]
    #[cfg_attr(
        feature = "clap",
        value(name = "bb-cmopso", help = "The paper's BB-CMOPSO (Section 5)")
    )]
    BbCmopso,
    /// NSGA-II (Deb et al. 2002) with Deb's constrained dominance: [`crate::Nsga2`].
    #[cfg_attr(
        feature = "clap",
        value(
            name = "nsga2",
            help = "NSGA-II (Deb et al. 2002) with Deb's constrained dominance"
        )
    )]
    Nsga2,
}

impl AlgorithmKind {
    /// Every optimiser, in a fixed order.
    pub const ALL: [AlgorithmKind; 2] = [AlgorithmKind::BbCmopso, AlgorithmKind::Nsga2];

    /// The optimiser's name as the command line and every file write it.
    pub fn name(self) -> &'static str {
        match self {
            AlgorithmKind::BbCmopso => "bb-cmopso",
            AlgorithmKind::Nsga2 => "nsga2",
        }
    }
}

impl std::fmt::Display for AlgorithmKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_distinct_and_kebab_case() {
        let names: Vec<&str> = AlgorithmKind::ALL.iter().map(|a| a.name()).collect();
        assert_eq!(names, ["bb-cmopso", "nsga2"]);
    }

    #[cfg(feature = "serde")]
    #[test]
    fn serde_writes_the_name() {
        let text = serde_json::to_string(&AlgorithmKind::BbCmopso).unwrap_or_default();
        assert_eq!(text, "\"bb-cmopso\"");
        let back: AlgorithmKind = serde_json::from_str("\"nsga2\"").unwrap_or_default();
        assert_eq!(back, AlgorithmKind::Nsga2);
    }
}
