#!/usr/bin/env bash
# Whole-process time of `trackstation simulate` against an Octave loop of the same law on the same
# reference, and a check that the two loops are the same law (docs/performance.md, "simulate against
# an Octave loop").
#
# The law: Eqs. 10-11 (tracking error in the robot frame, e3 wrapped to (-pi, pi]), Eqs. 13 and 17
# (u1 = u_r1 cos e3 + k1 e1, u2 = u_r2 + sign(u_r1) k2 e2 + k3 e3), Eqs. 21-22 (scheduled gains,
# zeta 0.9, g 85), feedforward Eqs. 7-9 from the analytic derivatives, and an Euler step of Eq. 6 at
# Ts = 0.033 s from (1.1, 0.8, 0). The reference: the figure-eight x = 1.1 + 0.7 sin(2 pi t / 30),
# y = 0.9 + 0.7 sin(4 pi t / 30) at t = k Ts, k = 0..90909 (3000 s, 90,910 samples).
#
# Usage: bench/octave-vs-simulate.sh [TRACKSTATION] [RUNS]
#   TRACKSTATION  the executable to time (default build-release/app/trackstation: a Release build,
#                 cmake -S . -B build-release -G Ninja -DCMAKE_BUILD_TYPE=Release -DTS_BUILD_TESTS=OFF)
#   RUNS          runs of trackstation (default 11); Octave runs 3 times (a run takes seconds)
# Prints each tool's median wall and CPU (user + sys) time over its runs and their ratios; exits 1 if
# the final poses or errors differ by more than the tolerance.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
exe="${1:-$root/build-release/app/trackstation}"
runs="${2:-11}"
octave_runs=3
tolerance=1e-8  # m and rad: the table holds 9 decimals (about 1e-9 here), the loops' arithmetic is the same

if [[ ! -x "$exe" ]]; then
  echo "octave-vs-simulate: $exe: no such executable (build it, or give its path)" >&2
  exit 2
fi
if ! command -v octave >/dev/null; then
  if [[ "$(id -u)" == 0 ]]; then
    echo "octave-vs-simulate: installing octave" >&2
    apt-get install -y --no-install-recommends octave >&2
  else
    echo "octave-vs-simulate: octave is missing: sudo apt-get install -y --no-install-recommends octave" >&2
    exit 2
  fi
fi
# octave-cli: the interpreter without the GUI libraries (both come with the octave package).
octave=(octave --no-gui)
command -v octave-cli >/dev/null && octave=(octave-cli)
command -v python3 >/dev/null || { echo "octave-vs-simulate: python3 is missing (it writes the table)" >&2; exit 2; }

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# --- The reference table: t,x,y,dx,dy,ddx,ddy with the analytic derivatives. ------------------
python3 - "$work/eight.csv" <<'PY'
import math, sys
ts, n = 0.033, 90910
w1, w2 = 2 * math.pi / 30, 4 * math.pi / 30
with open(sys.argv[1], "w") as f:
    f.write("t,x,y,dx,dy,ddx,ddy\n")
    for k in range(n):
        t = k * ts
        s1, c1, s2, c2 = math.sin(w1 * t), math.cos(w1 * t), math.sin(w2 * t), math.cos(w2 * t)
        f.write("%.3f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f\n" % (
            t, 1.1 + 0.7 * s1, 0.9 + 0.7 * s2, 0.7 * w1 * c1, 0.7 * w2 * c2,
            -0.7 * w1 * w1 * s1, -0.7 * w2 * w2 * s2))
PY

# --- The Octave loop: the reference computed up front, then one step per sample. --------------
cat >"$work/loop.m" <<'OCTAVE'
ts = 0.033; n = 90910; zeta = 0.9; g = 85;
t = (0:n-1) * ts;
w1 = 2*pi/30; w2 = 4*pi/30;
xr = 1.1 + 0.7*sin(w1*t);      yr = 0.9 + 0.7*sin(w2*t);
dx = 0.7*w1*cos(w1*t);         dy = 0.7*w2*cos(w2*t);
ddx = -0.7*w1^2*sin(w1*t);     ddy = -0.7*w2^2*sin(w2*t);
x = 1.1; y = 0.8; th = 0;
e1 = 0; e2 = 0; e3 = 0;
tic;
for k = 1:n
  % Eqs. 7-9: feedforward from the reference's derivatives (forward driving).
  sp2 = dx(k)^2 + dy(k)^2;
  vr = sqrt(sp2);
  wr = (dx(k)*ddy(k) - dy(k)*ddx(k)) / sp2;
  thr = atan2(dy(k), dx(k));
  % Eqs. 10-11: the error in the robot frame, e3 wrapped to (-pi, pi].
  c = cos(th); s = sin(th);
  ex = xr(k) - x; ey = yr(k) - y;
  e1 = c*ex + s*ey;
  e2 = -s*ex + c*ey;
  e3 = thr - th;
  if !(e3 > -pi && e3 <= pi)
    e3 = mod(e3 + pi, 2*pi);
    if e3 <= 0, e3 = e3 + 2*pi; end
    e3 = e3 - pi;
  end
  % Eqs. 21-22: scheduled gains.
  wn = sqrt(wr^2 + g*vr^2);
  k1 = 2*zeta*wn; k2 = g*abs(vr); k3 = k1;
  % Eqs. 13, 17.
  v = vr*cos(e3) + k1*e1;
  w = wr + sign(vr)*k2*e2 + k3*e3;
  % Eq. 6, one Euler step to the next sample (none after the last).
  if k < n
    dt = t(k+1) - t(k);
    x = x + v*cos(th)*dt;
    y = y + v*sin(th)*dt;
    th = th + w*dt;
  end
end
loop_s = toc;
printf("%.17g %.17g %.17g %.17g %.17g %.17g %.6f\n", x, y, th, e1, e2, e3, loop_s);
OCTAVE

simulate=("$exe" simulate --reference "$work/eight.csv" --ts 0.033 --initial 1.1,0.8,0
          --gains scheduled:0.9,85 --integrator euler --plant ideal --quiet)

# --- Same law? Final pose and errors of both loops. --------------------------------------------
octave_out="$("${octave[@]}" --norc --quiet "$work/loop.m" 2>/dev/null)"
"${simulate[@]}" --csv "$work/simulate.csv"
python3 - "$work/simulate.csv" "$octave_out" "$tolerance" <<'PY' || exit 1
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
last = rows[-1]
ours = [float(last[k]) for k in ("x", "y", "theta", "e1", "e2", "e3")]
theirs = [float(v) for v in sys.argv[2].split()[:6]]
tol = float(sys.argv[3])
diff = max(abs(a - b) for a, b in zip(ours, theirs))
print("samples: %d; final pose (x, y, theta) and error (e1, e2, e3):" % len(rows))
print("  trackstation %s" % " ".join("%.9g" % v for v in ours))
print("  octave       %s" % " ".join("%.9g" % v for v in theirs))
print("  largest difference %.2g (tolerance %g): %s" % (diff, tol, "same law" if diff <= tol else "DIFFERENT"))
sys.exit(0 if diff <= tol and len(rows) == 90910 else 1)
PY

# --- Timing: whole processes, wall and CPU. -----------------------------------------------------
TIMEFORMAT='%R %U %S'
time_runs() {  # time_runs COUNT COMMAND...: one "wall cpu" line per run
  local count="$1"; shift
  for ((i = 0; i < count; i++)); do
    { time "$@" >/dev/null 2>&1; } 2>&1 | awk '{ printf "%s %.3f\n", $1, $2 + $3 }'
  done
}
median() {  # median FIELD < lines
  sort -g -k"$1","$1" | awk -v f="$1" '{ v[NR] = $f } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'
}
echo "load before: $(uptime | sed 's/.*load average: //')"
octave_times="$(time_runs "$octave_runs" "${octave[@]}" --norc --quiet "$work/loop.m")"
simulate_times="$(time_runs "$runs" "${simulate[@]}")"
echo "load after:  $(uptime | sed 's/.*load average: //')"
ow="$(median 1 <<<"$octave_times")"; oc="$(median 2 <<<"$octave_times")"
sw="$(median 1 <<<"$simulate_times")"; sc="$(median 2 <<<"$simulate_times")"
printf 'octave loop (whole process, median of %d):          wall %.3f s, cpu %.3f s\n' "$octave_runs" "$ow" "$oc"
printf 'trackstation simulate (whole process, median of %d): wall %.3f s, cpu %.3f s\n' "$runs" "$sw" "$sc"
awk -v ow="$ow" -v oc="$oc" -v sw="$sw" -v sc="$sc" \
  'BEGIN { printf "ratio octave / trackstation: wall %.1fx, cpu %.1fx (target >= 50x)\n", ow / sw, oc / sc }'
