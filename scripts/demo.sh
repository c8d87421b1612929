#!/usr/bin/env bash
# The bundled example as far as the pipeline exists: the contact-law tester on
# each law family through a full load–unload–tension–break cycle, and its plot.
#   usage: scripts/demo.sh BUILD_DIR OUT_DIR
set -euo pipefail
build=${1:-build}
out=${2:-out/demo}
here=$(cd "$(dirname "$0")/.." && pwd)
dem="$build/bin/greenbody-dem"
cases="$here/examples/law_test"
mkdir -p "$out"

echo "== 1/3 sample the elastic-plastic adhesive preset into a contact_law.h5"
"$dem" law-table "$cases/elastic_plastic_adhesive.toml" --out "$out/table"

echo "== 2/3 law tester: one contact through load, unload, bonded tension, break, shear"
"$dem" law-test "$cases/hertz_mindlin.toml" --out "$out/law_test_hertz_mindlin"
"$dem" law-test "$cases/elastic_plastic_adhesive.toml" --out "$out/law_test_elastic_plastic_adhesive"
"$dem" law-test "$cases/tabulated.toml" --set law.file="$(cd "$out" && pwd)/table/contact_law.h5" \
  --out "$out/law_test_tabulated"

echo "== 3/3 plot"
/usr/bin/python3 "$here/scripts/plot_law_test.py" "$out/law_test_hertz_mindlin" \
  "$out/law_test_elastic_plastic_adhesive" "$out/law_test_tabulated" --out "$out/law_families.png"
echo "demo: done; open $out/law_families.png"
