#!/usr/bin/env bash
# DTU's DYTSI as a peer (issue 35), outside CI: build it from a fetched snapshot in a
# scratch folder (with the three fixes today's compilers and Xerces 3.2 need), run its
# Cooperrider transient input and subsets of its straight-track ramp (below), and print
# its figures beside the project's (bench/peer_dytsi.py, exit 1 when one misses its aim)
# and the CPU of both (bench/bench_car.py). Run from the repository with its .venv active
# (source .ci/env).
#
#   [GYRO=1] bash bench/peer_dytsi.sh [DYTSI_SOURCE] [SCRATCH]
#
# GYRO=1: also a copy of DYTSI with its wheelset's gyroscopic roll term corrected
# (SCRATCH-gyro, MODEL.md 17.6) and its ramps beside the project's (about 20 more minutes).
# DYTSI_SOURCE: a git directory of github:daniele-bigoni/dytsi (the search tool's
# `fetch` puts one at /work/.mirror/daniele-bigoni+dytsi/repo) or a checkout; SCRATCH:
# where it is built and run (default /tmp/dytsi-peer). DYTSI is LGPL-3: it is built and
# run here, read to learn; none of its code or data enters this repository. Needs
# Debian's libgsl-dev libxerces-c-dev libboost-filesystem-dev libboost-system-dev
# pkg-config, a C++ compiler and make (installed if missing and run as root). The 10 s
# transient takes its sdirk solver about 6.5 minutes on this project's 2-core machine.
set -euo pipefail
SOURCE=${1:-/work/.mirror/daniele-bigoni+dytsi/repo}
SCRATCH=${2:-/tmp/dytsi-peer}
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)

if ! dpkg -s libgsl-dev libxerces-c-dev libboost-filesystem-dev libboost-system-dev \
        pkg-config g++ make >/dev/null 2>&1; then
    if [ "$(id -u)" = 0 ]; then
        apt-get install -y -q libgsl-dev libxerces-c-dev libboost-filesystem-dev \
            libboost-system-dev pkg-config g++ make
    else
        echo "peer_dytsi: install libgsl-dev libxerces-c-dev libboost-filesystem-dev" \
             "libboost-system-dev pkg-config g++ make first" >&2
        exit 2
    fi
fi

if [ ! -x "$SCRATCH/build/src/DYTSI" ]; then
    rm -rf "$SCRATCH" && mkdir -p "$SCRATCH"
    if [ -d "$SOURCE/.git" ] || git -C "$SOURCE" rev-parse --is-bare-repository >/dev/null 2>&1; then
        git -C "$SOURCE" archive HEAD | tar -x -C "$SCRATCH"
    else
        cp -r "$SOURCE"/. "$SCRATCH"
    fi
    # the fixes: Xerces 3.2 names its namespace xercesc (xercesc_3_1 in two files), and
    # isnan is std::isnan in C++11
    sed -i 's/xercesc_3_1::/xercesc::/g' "$SCRATCH/src/Application/Input/TransientCurve.cpp" \
        "$SCRATCH/src/Application/Input/XMLaux.cpp"
    sed -i 's/( isnan(/( std::isnan(/' "$SCRATCH/src/GeneralModel/Connector.cpp"
    mkdir -p "$SCRATCH/build"
    (cd "$SCRATCH/build" && ../configure -q --prefix="$SCRATCH/inst" \
        CXXFLAGS="-O2 -std=gnu++11 -fpermissive -w" && make -s -j2)
fi

cd "$SCRATCH/input"
# DYTSI's straight-track bifurcation input, its speeds narrowed (subsets: the whole
# 20-160 m/s at 1 m/s is 141 segments): the ramp up 100-125 m/s each from the input's
# disturbance (StartingValues type "all", as shipped), the ramp down 125-60 m/s each from
# the last speed's final state (type "first", in 5 m/s steps: a hunting segment costs DYTSI
# about 2 minutes; then on from 60 m/s in 1 m/s steps, below), and single 10 s segments
# at 100 m/s
# (decaying) and 125 m/s (hunting) timed alone for bench/bench_car.py
narrowed() {  # NAME START END STEP TYPE: a copy of the straight input with that range
    python3 - "$@" <<'PY'
import re, sys
name, start, end, step, kind = sys.argv[1:]
src = open("InputFiles/inputBifurcation-Cooperrider-straight.xml").read()
src = src.replace('TestName="01-BifurcationUp-Straight"', f'TestName="{name}"')
src = re.sub(r"<SpeedRange>.*?</SpeedRange>", f"<SpeedRange><StartValue>{start}</StartValue>"
             f"<EndValue>{end}</EndValue><StepSize>{step}</StepSize></SpeedRange>", src,
             flags=re.S)
src = src.replace('<StartingValues type="all">', f'<StartingValues type="{kind}">')
open(f"InputFiles/peer-{name}.xml", "w").write(src)
PY
}
run() {  # NAME: DYTSI on InputFiles/NAME.xml unless its output is there, timed
    local name=$1 out="Output/Cooperrider/${1#peer-}/output.dat"
    [ "$name" = inputTransient-Cooperrider ] && out=Output/Cooperrider/01-Transient/output.dat
    if [ ! -s "$out" ]; then
        echo "peer_dytsi: running DYTSI on $name ..."
        /usr/bin/time -o "$name.time" -f "%U" ../build/src/DYTSI -T -nt \
            "InputFiles/$name.xml" > "$name.log"
    fi
    [ -s "$name.time" ] && echo "peer_dytsi: DYTSI $name CPU $(cat "$name.time") s user"
    return 0
}
narrowed up-100-125 100.0 125.0 1.0 all
narrowed down-125-60-5 125.0 60.0 -5.0 first
narrowed one-100 100.0 100.0 1.0 all
narrowed one-125 125.0 125.0 1.0 all
for name in inputTransient-Cooperrider peer-up-100-125 peer-down-125-60-5 peer-one-100 \
        peer-one-125; do
    run "$name"
done
# the ramp down goes on below 60 m/s from where it ended (every body's state, its last
# row): in 1 m/s steps to 55 (where the large cycle folds), then in 5 m/s steps to 20
python3 "$HERE/dytsi_restart.py" down-59-55-1 59.0 55.0 -1.0 \
    Output/Cooperrider/down-125-60-5/output.dat
run peer-down-59-55-1
python3 "$HERE/dytsi_restart.py" down-50-20-5 50.0 20.0 -5.0 \
    Output/Cooperrider/down-59-55-1/output.dat
run peer-down-50-20-5
if [ "${GYRO:-0}" = 1 ]; then
    # which program is right at high speed and at the fold (MODEL.md 17.6): a second copy
    # of DYTSI with its wheelset's gyroscopic roll term (I_y - I_z) Omega psi_dot written
    # I_y Omega psi_dot, its ramp up 120-125 m/s and its ramp down as above
    G="$SCRATCH-gyro"
    if [ ! -x "$G/build/src/DYTSI" ]; then
        rm -rf "$G" && cp -r "$SCRATCH" "$G" && rm -rf "$G/input/Output" "$G"/input/*.time
        python3 - "$G/src/GeneralModel/WheelSetComponent.cpp" <<'PY'
import sys
path = sys.argv[1]
src = open(path).read()
old = ("(this->get_Iy() - this->get_Iz()) * (\n                     - Omega * cos_Phi_se * v / R +"
       "\n                    Omega * this->locY[PSIDOT] );")
new = ("(this->get_Iy() - this->get_Iz()) * (\n                     - Omega * cos_Phi_se * v / R) +"
       "\n                    this->get_Iy() * Omega * this->locY[PSIDOT];")
if old not in src:
    sys.exit("peer_dytsi: the gyroscopic roll term is not where it was: not patched")
open(path, "w").write(src.replace(old, new))
PY
        (cd "$G/build" && make -s -j2)
    fi
    (
        cd "$G/input"
        narrowed up-120-125 120.0 125.0 1.0 all
        narrowed down-125-60-5 125.0 60.0 -5.0 first
        for name in peer-up-120-125 peer-down-125-60-5; do
            run "$name"
        done
        python3 "$HERE/dytsi_restart.py" down-59-55-1 59.0 55.0 -1.0 \
            Output/Cooperrider/down-125-60-5/output.dat
        run peer-down-59-55-1
    )
fi
cd "$HERE/.."
OUT="$SCRATCH/input/Output/Cooperrider"
python3 bench/peer_dytsi.py --rsgeo "$SCRATCH/input/RSGEO/1o40/RSGEO.dat" \
    --transient "$OUT/01-Transient/output.dat" --up "$OUT/up-100-125/output.dat" \
    --down "$OUT/down-125-60-5/output.dat" "$OUT/down-59-55-1/output.dat" \
    "$OUT/down-50-20-5/output.dat" || status=$?
if [ "${GYRO:-0}" = 1 ]; then
    GOUT="$SCRATCH-gyro/input/Output/Cooperrider"
    echo "peer_dytsi: against DYTSI with I_y Omega psi_dot (GYRO=1):"
    python3 bench/peer_dytsi.py --rsgeo "$SCRATCH/input/RSGEO/1o40/RSGEO.dat" \
        --up "$GOUT/up-120-125/output.dat" \
        --down "$GOUT/down-125-60-5/output.dat" "$GOUT/down-59-55-1/output.dat" || true
fi
python3 bench/bench_car.py --rsgeo "$SCRATCH/input/RSGEO/1o40/RSGEO.dat" \
    --dytsi "$SCRATCH/input"  # DYTSI's one-100 and one-125 timed again, in turns
exit "${status:-0}"
