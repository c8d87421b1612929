#pragma once
// greenbody run: the whole method as one command (issue 7).
//
//   granule tests ─► greenbody-calibrate all ─► DIR/calibrate/law/contact_law.h5
//                 (or law.source = "preset": the analytic law of [dem.law])
//   for each D in pipeline.relative_densities:
//       greenbody-dem compact  ─► DIR/compact_D050
//       greenbody-dem crush --from DIR/compact_D050 --set crush.direction=axial|diametral
//                              ─► DIR/crush_D050_axial, DIR/crush_D050_diametral
//   scripts/make_report.py     ─► DIR/report/index.html, report.md
//
// Each stage runs the sibling executable (next to `greenbody`) as a child
// process on a case file the pipeline generates (DIR/cases/<stage>.toml) from
// the pass-through tables of pipeline.toml ([dem.*], [calibrate.*], see
// pass_through.h). DIR/<stage>/stage.json records the stage's input hash —
// sha256 of the generated case, of the executable and its version, of the
// input data files and of the stages it starts from — and whether it finished.
// A rerun skips every finished stage whose hash is unchanged; a stage that did
// not finish (killed) is rerun from scratch, or, with --resume, continued from
// the tool's own checkpoint. DIR/pipeline.json lists every stage for the report.
#include <filesystem>
#include <string>
#include <vector>

#include "common/case_file.h"

namespace greenbody::pipeline {

// The executables and the report script the pipeline drives.
struct Tools {
  std::filesystem::path dem, calibrate, python, report_script;
  std::string dem_defaults, crush_defaults, calibrate_defaults;  // their --print-defaults ("" = not available)
};

// Siblings of the running executable; python and the script from the build.
Tools locate_tools();

// The pipeline's own tables and the pass-through tables of the tools found.
config::Schema pipeline_schema(const Tools& tools);

struct RunOptions {
  std::filesystem::path pipeline_file;
  std::vector<std::string> overrides;  // --set, applied after the file (and after [quick])
  std::filesystem::path out_dir;
  bool quick = false;    // apply [quick] dem_set / calibrate_set
  bool resume = false;   // unfinished stages continue from the tools' checkpoints
  bool echo = true;      // copy the tools' output lines to stderr
};

// Loads and validates the pipeline case (file, [quick], --set).
config::Case load_pipeline_case(const config::Schema& schema, const RunOptions& options);

// Runs every stage and the report. Exit code: 0 all done (stages reported as
// not available by their tool do not count as failures), 1 a stage failed, 3
// an output error of a stage, 128 + n when stopped by signal n.
int run_pipeline(const Tools& tools, const config::Schema& schema, const RunOptions& options,
                 const std::string& command);

}  // namespace greenbody::pipeline
