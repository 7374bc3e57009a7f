# Read by CTest after Catch2 discovery (tests.cmake): the end-to-end daemon tests run the twin and
# the daemon as processes for minutes under the sanitizers, so they run in the Release pass only.
set_tests_properties(
  "daemon: A full kb4 alignment over CA ends within 5 % of the twin's known optimum (normalized gap)"
  "daemon: Stop during a move halts every motor and reaches Stopped within one second"
  "daemon: SIGKILL mid-run, then the restarted daemon resumes without losing a sample or repeating initial sampling"
  "daemon: A camera fault mid-run marks samples invalid without ending the run"
  "daemon: A PV disconnect holds the run in Fault and the run continues when the PV returns"
  "daemon: A write to Start from a host that the configuration does not allow is refused"
  "daemon: Every PV the generic panel names exists on a running daemon"
  "daemon: SIGTERM stops the daemon cleanly: motors stopped, journal closed, exit status 0"
  PROPERTIES LABELS "no-sanitizer;e2e")
