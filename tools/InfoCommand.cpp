#include "Commands.h"

namespace scanvdb::cli {

void addInfoCommand(CLI::App& app)
{
    app.add_subcommand("info", "info (not yet implemented)");
}

} // namespace scanvdb::cli
