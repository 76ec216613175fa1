# Writes generated/rpbc/version.hpp at every build (not only at configure time), so the commit
# in every provenance record is the one actually built. configure_file leaves the file alone
# when nothing changed, so an unchanged commit rebuilds nothing.
execute_process(COMMAND git -C ${SOURCE_DIR} describe --always --dirty --abbrev=12 --exclude=*
                OUTPUT_VARIABLE RPBC_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT RPBC_GIT_COMMIT)
  set(RPBC_GIT_COMMIT "unknown")
endif()
configure_file(${SOURCE_DIR}/cmake/version.hpp.in ${OUT} @ONLY)
