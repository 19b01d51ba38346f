// A free TCP port on 127.0.0.1 for the daemon tests: bound, read back and released (another
// process could take it in between; the tests that start daemons retry or fail loudly).
#pragma once

namespace mimic::test {

int FreeTcpPort();

}  // namespace mimic::test
