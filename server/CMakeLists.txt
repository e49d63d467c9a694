# server/: the service library (service/: HTTP listener, worker pool, job
# runner, service database and log) and the `strapgrav` executable (cli/:
# the command line, one subcommand per cmd_*.cpp) that links it. The
# integration tests link the library too.
add_subdirectory(service)
add_subdirectory(cli)
