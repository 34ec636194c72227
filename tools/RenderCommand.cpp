#include "Commands.h"

namespace scanvdb::cli {

void addRenderCommand(CLI::App& app)
{
    app.add_subcommand("render", "render (not yet implemented)");
}

} // namespace scanvdb::cli
