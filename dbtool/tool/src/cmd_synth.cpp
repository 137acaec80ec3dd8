// `synth corpus OUTDIR [--seed N]` and `synth avatar OUT.glb`: the bundled sample corpus and avatar.

#include <cstdio>

#include "args.h"
#include "commands.h"
#include "report.h"

namespace signcom::tool {

int cmd_synth(const Argv& argv) {
  (void)argv;
  print_error({ErrorCode::unsupported, "synth", "the generators are not wired yet"});
  return 2;
}

}  // namespace signcom::tool
