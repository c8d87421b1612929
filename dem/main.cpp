// greenbody-dem: the contact law, its tester and (later) the DEM of die
// compaction and crushing. A thin shell over the greenbody_dem library.
#include <CLI/CLI.hpp>

#include "common/cli.h"
#include "dem/cli/bench_compact.h"
#include "dem/cli/commands.h"
#include "dem/stages/die_compaction.h"

int main(int argc, char** argv) {
  using namespace greenbody;
  CLI::App app{"greenbody DEM: contact law tester and tables, die compaction in stages (crushing follows)",
               "greenbody-dem"};
  app.require_subcommand(1);

  const config::Schema test_schema = dem::law_test_schema();
  cli::CaseOptions test_options;
  auto* test = app.add_subcommand("law-test", "Drive one contact through a prescribed history of h and u_t; "
                                              "writes law_test.csv, summary.json");
  cli::add_case_options(*test, test_options, test_schema);

  const config::Schema table_schema = dem::law_table_schema();
  cli::CaseOptions table_options;
  auto* table = app.add_subcommand("law-table", "Sample an analytic preset onto the tables of a contact_law.h5");
  cli::add_case_options(*table, table_options, table_schema);

  const config::Schema bench_schema = dem::bench_compact_schema();
  cli::CaseOptions bench_options;
  auto* bench = app.add_subcommand("bench-compact", "The peer benchmark die-fill-compact (../shared/bench/dem): "
                                                    "compact a periodic packing with a punch; writes compaction.csv, "
                                                    "summary.json and prints particle-steps/s");
  cli::add_case_options(*bench, bench_options, bench_schema);

  const config::Schema compact_schema = dem::die_compaction_schema();
  cli::CaseOptions compact_options;
  auto* compact = app.add_subcommand("compact", "Die compaction in stages (fill, compact, unload, eject); writes "
                                                "compaction.csv, summary.json, effective_case.toml");
  cli::add_case_options(*compact, compact_options, compact_schema);

  return cli::run_tool(app, argc, argv, [&] {
    const std::string command = cli::command_line(argc, argv);
    if (compact->parsed()) {
      const auto c = cli::load_case(compact_options, compact_schema);
      return dem::run_compact(c, io::OutputDir(compact_options.out_dir), command);
    }
    if (bench->parsed()) {
      const auto c = cli::load_case(bench_options, bench_schema);
      return dem::run_bench_compact(c, io::OutputDir(bench_options.out_dir), command);
    }
    if (test->parsed()) {
      const auto c = cli::load_case(test_options, test_schema);
      return dem::run_law_test(c, io::OutputDir(test_options.out_dir), command);
    }
    const auto c = cli::load_case(table_options, table_schema);
    return dem::run_law_table(c, io::OutputDir(table_options.out_dir), command);
  });
}
