# Turns a text file into a C++ source defining `const std::string& NAME()` in NAMESPACE.
# Run as: cmake -DIN=file -DOUT=file.cpp -DNAME=fn -DNAMESPACE=ns -P embed.cmake
file(READ "${IN}" content HEX)
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${content}")
file(WRITE "${OUT}.tmp"
"// Generated from ${IN} by cmake/embed.cmake; do not edit.\n#include <string>\nnamespace ${NAMESPACE} {\nconst std::string& ${NAME}() {\n  static const char data[] = {${bytes} 0};\n  static const std::string s(data, sizeof(data) - 1);\n  return s;\n}\n}  // namespace ${NAMESPACE}\n")
file(COPY_FILE "${OUT}.tmp" "${OUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUT}.tmp")
