# Fails unless the document README (README.md, docs/guide.md, ...) contains the file EXAMPLE verbatim as a
# ```cpp block, so the code a reader copies is the code a test compiles (run with cmake -P).
file(READ ${README} readme)
file(READ ${EXAMPLE} example)
string(FIND "${readme}" "```cpp\n${example}```" position)
if(position EQUAL -1)
  message(FATAL_ERROR "${README} does not contain ${EXAMPLE} verbatim in a ```cpp block: update one of them")
endif()
message(STATUS "${README} shows ${EXAMPLE} verbatim")
