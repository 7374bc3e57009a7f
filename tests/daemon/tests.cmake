# The test support's Subprocess is daemon/process's Child (the same fork/exec as alignd demo's).
target_link_libraries(alignd_test_support PUBLIC alignd_process)

# End-to-end daemon tests (tests/daemon/e2e_test.cpp, hidden from Catch2 discovery by [.]): the
# twin and the daemon run as separate processes over loopback CA. Each is one CTest entry here,
# labelled no-sanitizer: under ASan a full alignment takes many minutes.
set(daemon_e2e_tests
  "A full kb4 alignment over CA ends within 5 % of the twin's known optimum (normalized gap)"
  "Stop during a move halts every motor and reaches Stopped within one second"
  "After SIGKILL mid-run the restarted daemon resumes without losing a sample"
  "A camera fault mid-run marks samples invalid without ending the run"
  "A PV disconnect holds the run in Fault and the run continues when the PV returns"
  "A PV still disconnected after the fault timeout ends the run in Stopped with every motor stopped and the PV named"
  "A write to Start from a host that the configuration does not allow is refused"
  "Every PV the generic panel names exists on a running daemon"
  "SIGTERM stops the daemon cleanly with motors stopped and the journal closed"
  "Several configurations are served as the Config enum and SIGHUP reloads them only when all are valid"
)
foreach(name ${daemon_e2e_tests})
  add_test(NAME "daemon: ${name}" COMMAND test_daemon "${name}")
  set_tests_properties("daemon: ${name}" PROPERTIES
    ENVIRONMENT "EPICS_CA_AUTO_ADDR_LIST=NO;EPICS_CA_ADDR_LIST=127.0.0.1;ALIGND_TEST=1"
    LABELS "no-sanitizer;e2e" TIMEOUT 600 RUN_SERIAL ON)
endforeach()
