# pyepics (Debian's python3-pyepics, run by /usr/bin/python3) as an independent client of the
# project's CA server. Each entry starts the server in test_epics and runs one script of
# tests/epics/pyepics/ against it on a free loopback port (EPICS_CA_ADDR_LIST=127.0.0.1:<port>).
set(pyepics_env "EPICS_CA_AUTO_ADDR_LIST=NO;EPICS_CA_ADDR_LIST=127.0.0.1;ALIGND_TEST=1")
add_test(NAME "epics: pyepics caget of every native type and DBR form and a 4 MiB array"
         COMMAND test_epics "[pyepics-caget]")
add_test(NAME "epics: pyepics caput with wait and camonitor and denied writes"
         COMMAND test_epics "[pyepics-caput]")
set_tests_properties(
  "epics: pyepics caget of every native type and DBR form and a 4 MiB array"
  "epics: pyepics caput with wait and camonitor and denied writes"
  PROPERTIES ENVIRONMENT "${pyepics_env}" TIMEOUT 300 LABELS pyepics)
