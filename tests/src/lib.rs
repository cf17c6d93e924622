//! System tests: see tests/tests/.
