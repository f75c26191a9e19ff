# Builds and runs SOURCE with only `pkg-config --cflags --libs MODULES` (default: deepcut),
# against the package installed in PREFIX. Arguments: PREFIX, LIBDIR, CXX, SOURCE, OUT, and
# MODULES (space-separated). Modules needing other packages (deepcut-oiio needs OpenImageIO) find
# those in the system's pkg-config folders; deepcut itself only in PREFIX.
find_program(PKG_CONFIG pkg-config REQUIRED)
if(NOT MODULES)
  set(MODULES deepcut)
endif()
separate_arguments(MODULES UNIX_COMMAND "${MODULES}")
set(ENV{PKG_CONFIG_PATH} "${PREFIX}/${LIBDIR}/pkgconfig")
if(MODULES STREQUAL "deepcut")
  set(ENV{PKG_CONFIG_LIBDIR} "${PREFIX}/${LIBDIR}/pkgconfig")
endif()
execute_process(COMMAND ${PKG_CONFIG} --variable=pcfiledir deepcut
  OUTPUT_VARIABLE pcdir OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
if(NOT pcdir STREQUAL "${PREFIX}/${LIBDIR}/pkgconfig")
  message(FATAL_ERROR "pkg-config found deepcut in ${pcdir}, not under ${PREFIX}")
endif()
execute_process(COMMAND ${PKG_CONFIG} --cflags --libs ${MODULES}
  OUTPUT_VARIABLE flags OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
message(STATUS "pkg-config --cflags --libs ${MODULES}: ${flags}")
separate_arguments(flags UNIX_COMMAND "${flags}")
file(MAKE_DIRECTORY "${OUT}")
execute_process(COMMAND ${CXX} -std=c++17 -Wall -Wextra -Werror "${SOURCE}" ${flags}
                        -o "${OUT}/deepcut_consumer"
  COMMAND_ECHO STDOUT COMMAND_ERROR_IS_FATAL ANY)
execute_process(COMMAND "${OUT}/deepcut_consumer" COMMAND_ERROR_IS_FATAL ANY)
