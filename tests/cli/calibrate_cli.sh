#!/usr/bin/env bash
# usage: calibrate_cli.sh GREENBODY_CALIBRATE GREENBODY_DEM SCRATCH_DIR SOURCE_DIR
set -u
calibrate=$1
dem=$2
scratch=$3
src=$4
source "$src/tests/cli/cli_lib.sh"
rm -rf "$scratch" && mkdir -p "$scratch"
cd "$scratch"

expect 0 "--help lists the subcommands" "check" -- "$calibrate" --help
expect 0 "--version names tool and revision" "greenbody-calibrate|git" -- "$calibrate" --version
expect 0 "check --help documents the tolerances" "--tolerance-unload" -- "$calibrate" check --help
expect 2 "check: missing file" "missing.h5" -- "$calibrate" check missing.h5
echo "not hdf5" > fake.h5
expect 2 "check: not an HDF5 file" "fake.h5" -- "$calibrate" check fake.h5
"$dem" law-table --out table > /dev/null
expect 2 "check: a sampled preset has no FE runs to check" "no /fe_runs|law-table" -- "$calibrate" check table/contact_law.h5
expect 105 "check: a negative tolerance is refused by the parser" "tolerance" -- \
  "$calibrate" check table/contact_law.h5 --tolerance-load -1
finish
