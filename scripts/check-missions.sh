#!/usr/bin/env bash
# The mission files of a plan over the real-DEM fixture, as real clients read them (kept out
# of CI: it installs pip packages and talks UDP to a fake autopilot).
#
#   scripts/check-missions.sh [SKYFRONT_BINARY]     (default: target/debug/skyfront)
#
# For each vehicle (multirotor, fixed_wing, vtol) and firmware (px4, ardupilot, generic) it
# plans crates/mission/tests/fixtures/jacksboro.toml (exact altitude check; multirotors and
# VTOLs land at the target, fixed wings loiter there: a glide onto the target's DEM step is
# refused), then
#   - imports every mission_*.plan with MAVSDK (MissionRaw.import_qgroundcontrol_mission,
#     /work/shared/tools/mavsdk_import.py) while /work/shared/tools/fake_autopilot.py sends
#     PX4 or ArduPilot heartbeats (PX4 ones for generic);
#   - loads every mission_*.waypoints with pymavlink's mavwp;
#   - checks: a take-off item first, the planned nodes, the chosen end last, the same items in
#     both files, home on the DEM's ground at the start;
# and prints the items of one mission per vehicle kind as the clients read them. Needs
# python3 with venv; installs mavsdk and pymavlink into /tmp/skyfront-missions-venv.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
binary=${1:-$root/target/debug/skyfront}
tools=/work/shared/tools
venv=/tmp/skyfront-missions-venv
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
    "$venv/bin/pip" install --quiet mavsdk pymavlink
fi
work=$(mktemp -d)
fake=""
cleanup() {
    if [ -n "$fake" ]; then kill "$fake" 2>/dev/null || true; fi
    rm -rf "$work"
}
trap cleanup EXIT
fixture=$root/crates/mission/tests/fixtures/jacksboro.toml
dem=$root/crates/geometry/tests/fixtures/jacksboro_dem.asc
for vehicle in multirotor fixed_wing vtol; do
    end=land
    [ "$vehicle" = fixed_wing ] && end=loiter
    for firmware in px4 ardupilot generic; do
        run=$work/$vehicle-$firmware
        mkdir -p "$run"
        # The fixture with an absolute DEM path, the exact altitude check and this mission.
        sed -e "s|^path = .*|path = \"$dem\"|" -e '/^\[mission\]/,$d' "$fixture" >"$run/scenario.toml"
        printf '\n[sampling]\naltitude_check = "exact"\n\n[mission]\nvehicle = "%s"\nfirmware = "%s"\nend = "%s"\n' \
            "$vehicle" "$firmware" "$end" >>"$run/scenario.toml"
        "$binary" plan --scenario "$run/scenario.toml" --population 30 --iterations 12 --seed 5 \
            --out "$run/out" >"$run/summary.txt"
        grep -A8 '^Missions' "$run/summary.txt" | sed "s/^/[$vehicle $firmware] /"
    done
done
for autopilot in px4 ardupilot; do
    "$venv/bin/python" "$tools/fake_autopilot.py" --autopilot "$autopilot" --seconds 120 &
    fake=$!
    plans=()
    for vehicle in multirotor fixed_wing vtol; do
        if [ "$autopilot" = px4 ]; then
            firmwares="px4 generic"
        else
            firmwares="ardupilot"
        fi
        for firmware in $firmwares; do
            for plan in "$work/$vehicle-$firmware"/out/mission_*.plan; do
                [ -e "$plan" ] && plans+=("$plan")
            done
        done
    done
    "$venv/bin/python" "$tools/mavsdk_import.py" "$work/mavsdk-$autopilot.json" "${plans[@]}" \
        | tail -n +3 | sed "s|$work/||"
    kill "$fake" 2>/dev/null || true
    wait "$fake" 2>/dev/null || true
    fake=""
done
"$venv/bin/python" "$root/scripts/check_missions.py" "$work" "$dem"
