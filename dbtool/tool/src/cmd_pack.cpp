// `pack corpus.toml -o out.scpk [--rot-bits N] [--pos-bits N] [--fragment-frames N] [--format-version 1|2]`.

#include <unistd.h>

#include <cstdio>

#include "args.h"
#include "commands.h"
#include "pack_input.h"
#include "report.h"
#include "signcom/corpus/corpus.h"
#include "signcom/corpus/manifest.h"
#include "signcom/packer/pack_writer.h"

namespace signcom::tool {

int cmd_pack(const Argv& argv) {
  constexpr std::string_view kUsage =
      "corpus.toml -o out.scpk [--rot-bits N] [--pos-bits N] [--fragment-frames N] [--format-version 1|2]";
  auto args =
      Args::parse(argv, {}, {"o", "output", "rot-bits", "pos-bits", "fragment-frames", "format-version"});
  if (!args) return print_error(args.error()), 2;
  const auto out = args->value("o") ? args->value("o") : args->value("output");
  if (args->positionals().size() != 1 || !out) return usage_error("pack", kUsage);

  QuantisationOverrides q;
  for (auto [name, lo, hi, dst] :
       {std::tuple{"rot-bits", 4, 30, &q.rot_bits}, std::tuple{"pos-bits", 4, 30, &q.pos_bits},
        std::tuple{"fragment-frames", 1, 65535, &q.fragment_frames},
        std::tuple{"format-version", 1, 2, &q.format_version}}) {
    auto v = args->integer(name, lo, hi);
    if (!v) return print_error(v.error()), 2;
    if (*v) *dst = static_cast<int>(**v);
  }

  auto manifest = corpus::load_manifest(args->positionals()[0]);
  if (!manifest) return print_error(manifest.error()), 1;
  auto corpus = corpus::load_corpus(*manifest);
  if (!corpus) return print_error(corpus.error()), 1;
  for (const Error& w : corpus->warnings)
    std::fprintf(stderr, "signcom-dbtool: warning: %s\n", w.to_string().c_str());

  auto prepared = prepare_pack(*corpus, q);
  if (!prepared) return print_error(prepared.error()), 1;

  const bool tty = isatty(STDERR_FILENO) == 1;
  packer::ProgressFn progress;
  if (tty) {
    progress = [&](const packer::PackProgress& p) {
      if (p.fragments_done % 16 == 0 || p.fragments_done == p.fragments_total)
        std::fprintf(stderr, "\rpacking %s: %zu/%zu fragments", corpus->takes[p.sequence].name.c_str(),
                     p.fragments_done, p.fragments_total);
      return true;
    };
  }
  auto stats = packer::write_pack(prepared->input, *out, progress);
  if (tty) std::fprintf(stderr, "\n");
  if (!stats) return print_error(stats.error()), 1;

  const auto ratio = [](std::uint64_t raw, std::uint64_t packed) {
    return packed ? static_cast<double>(raw) / static_cast<double>(packed) : 0.0;
  };
  const std::uint64_t packed_motion = stats->packed_bytes - stats->packed_face_bytes;
  std::printf("%s: %llu sequences, %llu frames, %zu MotionIDs, %llu fragments\n", out->c_str(),
              static_cast<unsigned long long>(stats->sequences),
              static_cast<unsigned long long>(stats->frames), corpus->entries.size(),
              static_cast<unsigned long long>(stats->fragments));
  std::printf(
      "  motion %llu B -> %llu B (%.1f:1), face markers %llu B -> %llu B (%.1f:1), padding %llu B, "
      "file %llu B\n",
      static_cast<unsigned long long>(stats->raw_motion_bytes),
      static_cast<unsigned long long>(packed_motion), ratio(stats->raw_motion_bytes, packed_motion),
      static_cast<unsigned long long>(stats->raw_face_bytes),
      static_cast<unsigned long long>(stats->packed_face_bytes),
      ratio(stats->raw_face_bytes, stats->packed_face_bytes),
      static_cast<unsigned long long>(stats->padding_bytes),
      static_cast<unsigned long long>(stats->file_bytes));
  return 0;
}

}  // namespace signcom::tool
