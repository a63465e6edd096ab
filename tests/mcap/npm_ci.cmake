# Installs tests/mcap's npm packages (package-lock.json, exactly) into the build tree.
file(MAKE_DIRECTORY ${DST})
file(COPY ${SRC}/package.json ${SRC}/package-lock.json DESTINATION ${DST})
if(EXISTS ${DST}/node_modules/@mcap/core/package.json AND
   ${DST}/node_modules/.package-lock.json IS_NEWER_THAN ${SRC}/package-lock.json)
  return()
endif()
execute_process(COMMAND ${NPM} ci --no-audit --no-fund --loglevel=error WORKING_DIRECTORY ${DST} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "npm ci failed (${rc})")
endif()
