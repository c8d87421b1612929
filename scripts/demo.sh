#!/usr/bin/env bash
# The bundled example (README's first command): the whole method on Powder A,
# quick variant — plate tests -> material -> contact law -> die compaction to
# D = 0.45, 0.50, 0.55 -> axial and diametral crush -> OUT/report/index.html —
# then the contact-law tester on each law family and its plot.
#   usage: scripts/demo.sh BUILD_DIR OUT_DIR
# A rerun reuses every finished stage; a killed run resumes where it stopped.
set -euo pipefail
build=${1:-build}
out=${2:-out/demo}
here=$(cd "$(dirname "$0")/.." && pwd)
dem="$build/bin/greenbody-dem"
cases="$here/examples/law_test"
mkdir -p "$out"

echo "== 1/2 pipeline: Powder A, quick variant (coarse FE mesh, 2 000 granules)"
"$build/bin/greenbody" run "$here/examples/powder_A/pipeline.toml" --quick --resume --out "$out/powder_A"

echo "== 2/2 law tester: one contact of each family through load, unload, bonded tension, break, shear"
"$dem" law-table "$cases/elastic_plastic_adhesive.toml" --out "$out/law_families/table"
"$dem" law-test "$cases/hertz_mindlin.toml" --out "$out/law_families/hertz_mindlin"
"$dem" law-test "$cases/elastic_plastic_adhesive.toml" --out "$out/law_families/elastic_plastic_adhesive"
"$dem" law-test "$cases/tabulated.toml" --set law.file="$(cd "$out" && pwd)/law_families/table/contact_law.h5" \
  --out "$out/law_families/tabulated"
/usr/bin/python3 "$here/scripts/plot_law_test.py" "$out/law_families/hertz_mindlin" \
  "$out/law_families/elastic_plastic_adhesive" "$out/law_families/tabulated" --out "$out/law_families.png"
echo "demo: done; open $out/powder_A/report/index.html and $out/law_families.png"
