# tests/port — the CB-i protocol codec, the SocketCAN transport, the
# controller ↔ virtual robot loop over a socketpair seam and the checkpoint
# stores. Each part keeps its rules in its own file.
include(${CMAKE_CURRENT_SOURCE_DIR}/codec.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/transport.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/loop.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/storage.cmake OPTIONAL)
