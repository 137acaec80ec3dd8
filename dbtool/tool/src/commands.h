#pragma once
// The dbtool subcommands. Each returns the process exit status: 0 success, 1 failure of the work
// (bad input, failed check), 2 usage error. Errors go to stderr, results to stdout.

#include <string>
#include <vector>

namespace signcom::tool {

using Argv = std::vector<std::string>;

int cmd_inspect(const Argv& args);
int cmd_pack(const Argv& args);
int cmd_info(const Argv& args);
int cmd_query(const Argv& args);
int cmd_verify(const Argv& args);
int cmd_export(const Argv& args);
int cmd_synth(const Argv& args);
int cmd_face_eval(const Argv& args);

}  // namespace signcom::tool
