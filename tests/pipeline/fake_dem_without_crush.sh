#!/usr/bin/env bash
# A stand-in greenbody-dem that has `compact` but no `crush` subcommand (as the
# real tool had before crush existed): the pipeline must report the crush
# stages as not available and still finish its report. Writes a minimal
# compact output (summary.json, compaction.csv) with fixed numbers.
case "$1" in
  --version) echo "greenbody-dem 0.0.0-fake (git none)"; exit 0 ;;
  compact)
    if [[ "${2:-}" == "--print-defaults" ]]; then
      printf '[fill]\n# N\ncount = 300\n[compact]\n# target\ntarget_relative_density = 0.5\n[law]\n# family\nfamily = "elastic_plastic_adhesive"\nfile = ""\n'
      exit 0
    fi
    out=""
    while [[ $# -gt 0 ]]; do [[ "$1" == "--out" ]] && out=$2; shift; done
    mkdir -p "$out"
    printf '{\n  "compact_relative_density": 0.5,\n  "spring_back_axial": 0.03,\n  "eject_relative_density": 0.49\n}\n' > "$out/summary.json"
    printf 'time_s,relative_density,upper_punch_force_N,stage\n0,0.25,0,compact\n1,0.5,10,compact\n' > "$out/compaction.csv"
    exit 0 ;;
  *) echo "The following argument was not expected: $1"; echo "Run with --help for more information."; exit 109 ;;
esac
