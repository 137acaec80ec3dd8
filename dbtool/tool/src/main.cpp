// signcom-dbtool: the offline half of SignCom. Imports a corpus, packs it, inspects and checks packs.

#include <cstdio>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "commands.h"

namespace {

struct Command {
  std::string_view name;
  int (*run)(const signcom::tool::Argv&);
  std::string_view summary;
};

constexpr Command kCommands[] = {
    {"pack", signcom::tool::cmd_pack,
     "pack corpus.toml -o out.scpk [--rot-bits N] [--pos-bits N] [--fragment-frames N] [--format-version "
     "1|2]"},
    {"info", signcom::tool::cmd_info, "info PACK [--json]"},
    {"query", signcom::tool::cmd_query,
     "query PACK --gloss G [--gloss G2 ...] [--any] [--parts P1,P2] [--json]"},
    {"verify", signcom::tool::cmd_verify, "verify PACK [--manifest corpus.toml] [--json]"},
    {"export", signcom::tool::cmd_export, "export PACK (--motion ID | --gloss G[#k]) -o out.bvh"},
    {"inspect", signcom::tool::cmd_inspect, "inspect FILE.{bvh,c3d,eaf,pose} [--json] [--frame N]"},
    {"face-eval", signcom::tool::cmd_face_eval,
     "face-eval PACK [--manifest corpus.toml] [--json] [--trace OUT.csv] [--sweep M1,M2,...]"},
    {"synth", signcom::tool::cmd_synth, "synth corpus OUTDIR [--seed N] | synth avatar OUT.glb"},
};

void print_help(std::FILE* out) {
  std::fprintf(out, "signcom-dbtool: imports BVH/C3D/EAF corpora into SignCom packs (.scpk)\n\ncommands:\n");
  for (const Command& c : kCommands)
    std::fprintf(out, "  %.*s\n", static_cast<int>(c.summary.size()), c.summary.data());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    print_help(stderr);
    return 2;
  }
  const std::string_view name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    print_help(stdout);
    return 0;
  }
  const signcom::tool::Argv rest(argv + 2, argv + argc);
  for (const Command& c : kCommands)
    if (c.name == name) return c.run(rest);
  std::fprintf(stderr, "signcom-dbtool: unknown command '%s'\n", argv[1]);
  print_help(stderr);
  return 2;
}
