/// @file main.cpp
/// @brief The `scanvdb` executable: subcommands over the scanvdb library.

#include "Commands.h"
#include "ErrorReport.h"

#include <scanvdb/core/Error.h>
#include <scanvdb/core/MappingFault.h>
#include <scanvdb/core/OutputSet.h>
#include <scanvdb/core/Version.h>

#include <openvdb/openvdb.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <new>

int main(int argc, char** argv) {
    CLI::App app{"scanvdb: CT and MRI scans to sparse OpenVDB grids, and pictures of their "
                 "iso-surfaces"};
    app.set_version_flag("--version", std::string("scanvdb ") + scanvdb::kVersion);
    app.require_subcommand(1);
    scanvdb::cli::addConvertCommand(app);
    scanvdb::cli::addInfoCommand(app);
    scanvdb::cli::addRenderCommand(app);
    scanvdb::cli::addGifCommand(app);
    scanvdb::cli::addMergeCommand(app);
    scanvdb::cli::addViewCommand(app);

    // Temporaries go when the run is interrupted; a file-size limit fails a write instead of
    // killing the process.
    scanvdb::core::installSignalCleanup();
    // An input that another program shortens while it is mapped ends the run in one line naming
    // it, not in a bus error.
    scanvdb::core::installMappingFaultReport("scanvdb");
    // An exception that escapes where it cannot be caught (a worker thread, a destructor) still
    // ends in one line, no temporaries and exit 1, not in "terminate called...".
    std::set_terminate([] {
        scanvdb::core::removeAllTemporaries();
        std::string what = "an unexpected error ended the run";
        if (std::exception_ptr e = std::current_exception()) {
            try {
                std::rethrow_exception(e);
            } catch (const std::exception& x) {
                what = scanvdb::cli::describeError(x);
            } catch (...) {
            }
        }
        std::fprintf(stderr, "scanvdb: %s\n", what.c_str());
        std::_Exit(EXIT_FAILURE);
    });
    try {
        openvdb::initialize();
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        // --help and --version exit 0 through CLI11; a usage error gets one line naming the
        // option, like every other error (CLI11's own handler adds a second line).
        if (e.get_exit_code() == 0)
            return app.exit(e);
        std::cerr << "scanvdb: " << e.what() << " (see --help)\n";
        return e.get_exit_code();
    } catch (const std::exception& e) {
        std::cerr << "scanvdb: " << scanvdb::cli::describeError(e) << "\n";
        return EXIT_FAILURE;
    } catch (...) {
        std::cerr << "scanvdb: internal error: an unknown exception ended the run\n";
        return EXIT_FAILURE;
    }
    return EXIT_SUCCESS;
}
