file(GLOB tool_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_executable(polywear ${tool_srcs})
# Threads are the library's (lib/io: read-ahead and parse workers); the command has none.
target_link_libraries(polywear PRIVATE libpolywear)
install(TARGETS polywear RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
