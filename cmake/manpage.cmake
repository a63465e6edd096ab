# SPDX-License-Identifier: Apache-2.0
# corral.1 (gzipped: OUT.gz) from `CORRAL --help` and every command's --help, one level of
# subcommands deep (security init, scenario generate, ...): cmake -DCORRAL=bin/corral
# -DOUT=man/corral.1 -DVERSION=0.1.0 -P manpage.cmake. Written to a temporary name and
# renamed, so that a failure leaves no half-written page.
foreach(v CORRAL OUT VERSION)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "manpage.cmake: ${v} is not set")
  endif()
endforeach()

function(corral_help out_var)
  execute_process(COMMAND "${CORRAL}" ${ARGN} --help OUTPUT_VARIABLE text
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "manpage.cmake: corral ${ARGN} --help exited ${rc}: ${err}")
  endif()
  # Usage: corral ..., not the build tree's path.
  string(REPLACE "${CORRAL}" "corral" text "${text}")
  set(${out_var} "${text}" PARENT_SCOPE)
endfunction()

# The subcommand names listed under "Subcommands:" in a --help text.
function(corral_subcommands text out_var)
  string(REPLACE ";" "," text "${text}")
  string(REPLACE "\n" ";" lines "${text}")
  set(in OFF)
  set(names)
  foreach(line IN LISTS lines)
    if(line MATCHES "^[Ss][Uu][Bb][Cc][Oo][Mm][Mm][Aa][Nn][Dd][Ss]:")
      set(in ON)
    elseif(in AND line MATCHES "^  ([a-z][a-z0-9_-]*)")
      list(APPEND names "${CMAKE_MATCH_1}")
    elseif(in AND NOT line MATCHES "^ ")
      set(in OFF)
    endif()
  endforeach()
  set(${out_var} "${names}" PARENT_SCOPE)
endfunction()

# TEXT as a no-fill roff block: backslashes escaped, no line taken for a request.
function(corral_roff text out_var)
  string(REPLACE "\\" "\\e" text "${text}")
  string(REGEX REPLACE "(^|\n)([.'])" "\\1\\\\&\\2" text "${text}")
  string(REGEX REPLACE "\n+$" "" text "${text}")
  set(${out_var} ".nf\n${text}\n.fi\n" PARENT_SCOPE)
endfunction()

corral_help(top)
corral_roff("${top}" top_roff)
set(page ".TH CORRAL 1 \"\" \"corral ${VERSION}\" \"User Commands\"
.SH NAME
corral \\- cooperative hunting of a moving target by teams of simulated ground vehicles
.SH SYNOPSIS
.B corral
\\fICOMMAND\\fR [\\fIOPTIONS\\fR]
.SH DESCRIPTION
${top_roff}.SH COMMANDS
")
corral_subcommands("${top}" commands)
if(NOT commands)
  message(FATAL_ERROR "manpage.cmake: no subcommands found in corral --help")
endif()
foreach(c IN LISTS commands)
  corral_help(text ${c})
  corral_roff("${text}" roff)
  string(APPEND page ".SS \"corral ${c}\"\n${roff}")
  corral_subcommands("${text}" subs)
  foreach(s IN LISTS subs)
    corral_help(text ${c} ${s})
    corral_roff("${text}" roff)
    string(APPEND page ".SS \"corral ${c} ${s}\"\n${roff}")
  endforeach()
endforeach()
string(APPEND page ".SH FILES
.TP
.I /usr/share/corral/dds/
DDS profiles (udp-multicast.xml, initial-peers.xml, discovery-server.xml, ...)
.TP
.I /usr/share/corral/scenarios/
the shipped scenarios
.TP
.I /usr/share/corral/plot/
the plotting scripts of corral plot, bench and sweep
.TP
.I /usr/lib/systemd/system/corral-*.service
systemd units; their settings in /etc/corral/corral.env
(example: /usr/share/corral/systemd/corral.env.example)
.SH SEE ALSO
/usr/share/doc/corral/DEPLOY.md, /usr/share/doc/corral/README.md
")

set(tmp "${OUT}.tmp")
file(WRITE "${tmp}" "${page}")
file(RENAME "${tmp}" "${OUT}")
get_filename_component(dir "${OUT}" DIRECTORY)
get_filename_component(name "${OUT}" NAME)
# gzip -9n: no name, no time stamp (the same page gives the same .gz).
file(ARCHIVE_CREATE OUTPUT "${OUT}.gz.tmp" PATHS "${OUT}" FORMAT raw COMPRESSION GZip
     COMPRESSION_LEVEL 9 MTIME 0)
file(RENAME "${OUT}.gz.tmp" "${OUT}.gz")
