#include "Commands.h"

namespace scanvdb::cli {

void addConvertCommand(CLI::App& app)
{
    app.add_subcommand("convert", "convert (not yet implemented)");
}

} // namespace scanvdb::cli
