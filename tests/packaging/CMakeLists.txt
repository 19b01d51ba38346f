# The deployment pieces of deploy/ against this build: the example configs in the real daemons,
# the systemd units, the Debian package of cmake/Install.cmake and the Kubernetes manifests. Shell
# scripts given this build's folder; 77 is a skip (a tool this machine lacks, named in the output).

# deploy/etc/mimic/*.toml and deploy/k8s/base/config/*.toml bring up a learner, an actor and an
# evaluator (CURVE on with the latter), which stop with exit 0 on SIGTERM.
add_test(NAME packaging.configs
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/configs_test.sh ${CMAKE_BINARY_DIR}
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(packaging.configs PROPERTIES TIMEOUT 120)

# deploy/systemd: static checks, systemd-analyze verify over a root with this build's binaries,
# systemd-analyze security.
add_test(NAME packaging.systemd
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/systemd_test.sh ${CMAKE_BINARY_DIR}
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(packaging.systemd PROPERTIES TIMEOUT 60 SKIP_RETURN_CODE 77)

# cpack -G DEB: the package's control, files, conffiles and maintainer scripts.
add_test(NAME packaging.deb
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh ${CMAKE_BINARY_DIR}
                 ${PROJECT_VERSION}
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(packaging.deb PROPERTIES TIMEOUT 180 SKIP_RETURN_CODE 77)

# kubectl kustomize deploy/k8s/base and overlays/example, checked by check_k8s.py.
add_test(NAME packaging.k8s
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/k8s_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_VERSION}
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(packaging.k8s PROPERTIES TIMEOUT 60 SKIP_RETURN_CODE 77)
