#pragma once
// bench-compact: the peer benchmark "die-fill-compact" of
// ../shared/bench/dem/README.md run by greenbody's engine, so that its speed
// and its result (punch force, packing fraction) can be set beside LIGGGHTS's
// on the same work (bench/dem_compact/run.sh runs both).
#include <string>

#include "common/atomic_file.h"
#include "common/case_file.h"

namespace greenbody::dem {

config::Schema bench_compact_schema();
int run_bench_compact(const config::Case& c, const io::OutputDir& out, const std::string& command);

}  // namespace greenbody::dem
