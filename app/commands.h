#pragma once
// The subcommands of `decm`. Each takes the arguments after its name and returns the
// process exit code: 0 done, 1 failed, 2 bad input (file, line and key named),
// 3 the run went unstable (last good snapshot kept).
namespace decm::app {
int cmd_run(int argc, char** argv);
int cmd_info(int argc, char** argv);
int cmd_bench(int argc, char** argv);
int cmd_sweep(int argc, char** argv);
int cmd_validate(int argc, char** argv);
int cmd_accuracy(int argc, char** argv);
int cmd_render(int argc, char** argv);
int cmd_export(int argc, char** argv);
int cmd_movie(int argc, char** argv);
int cmd_figure(int argc, char** argv);
int cmd_view(int argc, char** argv);
// How this program was called (argv[0]), for commands that print a command to run again.
const char* program_path();
}  // namespace decm::app
