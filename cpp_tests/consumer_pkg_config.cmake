# Builds and runs consumer/main.cpp with only `pkg-config --cflags --libs deepcut`, against the
# package installed in PREFIX. Arguments: PREFIX, LIBDIR, CXX, SOURCE, OUT.
find_program(PKG_CONFIG pkg-config REQUIRED)
set(ENV{PKG_CONFIG_PATH} "${PREFIX}/${LIBDIR}/pkgconfig")
set(ENV{PKG_CONFIG_LIBDIR} "${PREFIX}/${LIBDIR}/pkgconfig")
execute_process(COMMAND ${PKG_CONFIG} --cflags --libs deepcut
  OUTPUT_VARIABLE flags OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
message(STATUS "pkg-config --cflags --libs deepcut: ${flags}")
separate_arguments(flags UNIX_COMMAND "${flags}")
file(MAKE_DIRECTORY "${OUT}")
execute_process(COMMAND ${CXX} -std=c++17 -Wall -Wextra -Werror "${SOURCE}" ${flags}
                        -o "${OUT}/deepcut_consumer"
  COMMAND_ECHO STDOUT COMMAND_ERROR_IS_FATAL ANY)
execute_process(COMMAND "${OUT}/deepcut_consumer" COMMAND_ERROR_IS_FATAL ANY)
