#!/usr/bin/env bash
# The paper's studies at full resolution, each followed by a comparison report:
#   brazilian  the Brazilian disk with the mesh at 0, 15, 30 and 45 degrees (Section 4.3)
#   shear      the shear plate with 0, 1 and 3 MPa of pre-compression (Section 4.2, Fig. 10)
#   beam       the notched beam in three-point bending (Section 4.1)
# Usage: scripts/paper-studies.sh [brazilian|shear|beam|all] [THREADS]
# Wall times on a 2-core machine are in docs/performance.md; `ldem check` estimates each run.
set -euo pipefail
cd "$(dirname "$0")/.."
study=${1:-all}
threads=${2:-0}
cargo build --release -p ldem-cli
ldem=target/release/ldem
mkdir -p runs/decks

brazilian() {
  $ldem preset brazilian-disk > runs/decks/brazilian-disk.toml
  local dirs=()
  for deg in 0 15 30 45; do
    $ldem run runs/decks/brazilian-disk.toml --threads "$threads" --out "runs/brazilian-$deg" \
      --set lattice.rotation_deg=$deg --set "title=\"Brazilian disk, mesh at $deg degrees\""
    dirs+=("runs/brazilian-$deg")
  done
  $ldem report --compare "${dirs[@]}" --out runs/compare-brazilian
}

shear() {
  local dirs=()
  for p in shear-plate shear-plate-1mpa shear-plate-3mpa; do
    $ldem preset $p > runs/decks/$p.toml
    $ldem run runs/decks/$p.toml --threads "$threads" --out "runs/$p"
    dirs+=("runs/$p")
  done
  $ldem report --compare "${dirs[@]}" --out runs/compare-shear
}

beam() {
  $ldem preset notched-beam > runs/decks/notched-beam.toml
  $ldem run runs/decks/notched-beam.toml --threads "$threads" --out runs/notched-beam
}

case $study in
  brazilian) brazilian ;;
  shear) shear ;;
  beam) beam ;;
  all) brazilian; shear; beam ;;
  *) echo "unknown study '$study': brazilian, shear, beam or all" >&2; exit 2 ;;
esac
