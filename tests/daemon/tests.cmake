# End-to-end daemon tests run the twin and the daemon as separate processes; under the sanitizers a
# full alignment takes far too long, so they run in the Release pass only.
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${CMAKE_CURRENT_LIST_DIR}/label_e2e.cmake")
