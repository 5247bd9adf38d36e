"""Helpers of the test suite: ``rosutil`` (domains, child environments, spinning, the runner in a
child process), ``rosnodes`` (small nodes of the clock tests)."""
