find_package(Doxygen 1.9 REQUIRED)

set(DUET_DOXYGEN_INPUT "${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/docs/pages")
set(DUET_DOXYGEN_MAINPAGE "${PROJECT_SOURCE_DIR}/docs/pages/mainpage.md")
set(DUET_DOXYGEN_STRIP "${PROJECT_SOURCE_DIR}/include")
set(DUET_DOXYGEN_OUTPUT "${CMAKE_CURRENT_BINARY_DIR}")
configure_file(Doxyfile.in "${CMAKE_CURRENT_BINARY_DIR}/Doxyfile" @ONLY)

add_custom_target(docs
  COMMAND Doxygen::doxygen "${CMAKE_CURRENT_BINARY_DIR}/Doxyfile"
  WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}"
  COMMENT "Doxygen: duet's API reference (warnings are errors)"
  VERBATIM)
