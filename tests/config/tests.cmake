# The ask-tell driver documented in docs/config.md, run as written against the built alignd.
add_test(NAME "config: the Python ask-tell driver of docs/config.md finds the optimum"
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/doc_example.py $<TARGET_FILE:alignd>
                 ${PROJECT_SOURCE_DIR}/docs/config.md)
set_tests_properties("config: the Python ask-tell driver of docs/config.md finds the optimum"
                     PROPERTIES TIMEOUT 300)
