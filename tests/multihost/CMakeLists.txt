# The daemons on four "hosts": network namespaces joined by veth pairs, CURVE on, actor1's link
# cut and then made lossy mid-run (tests/multihost/netns_test.sh). Needs root, `ip netns` and
# `tc`; exits 77 (skipped) without them. About 30 s.
add_test(NAME multihost.netns
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/netns_test.sh ${CMAKE_BINARY_DIR}
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(multihost.netns PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 PROCESSORS 2)
