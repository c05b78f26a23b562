#!/usr/bin/env bash
# Energy+gradient and Hessian-vector product of dcone against LAMMPS' force
# evaluation of the same configuration, measured in the same run, on one core.
# Usage: benches/eval_vs_lammps.sh [REPEAT]   (writes target/bench/eval_vs_lammps.csv)
set -euo pipefail
cd "$(dirname "$0")/.."
repeat=${1:-20}
cargo build --release --quiet
mkdir -p target/bench
out=target/bench/eval_vs_lammps.csv
echo "scene,n_vertices,n_contacts,energy_gradient_ms,hvp_ms,lammps_ms,speedup_vs_lammps" > "$out"
for s in r50_flat r50_fold r100_flat r100_fold r290_flat r290_fold; do
  j=$(./target/release/dcone --threads 1 bench eval "problems/bench/$s.toml" --repeat "$repeat" --lammps --json)
  python3 - "$s" "$j" >> "$out" <<'PY'
import json, sys
s, j = sys.argv[1], json.loads(sys.argv[2])
print(f"{s},{j['n_vertices']},{j['n_contacts']},{j['energy_gradient_ms']:.3f},{j['hvp_ms']:.3f},{j['lammps_ms']:.3f},{j['speedup_vs_lammps']:.3f}")
PY
  tail -n 1 "$out"
done
