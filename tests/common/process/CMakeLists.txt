# common::spawn and common::process: real children (true, false, sh, printf), no DDS.
busride_test(test_process SOURCES test_process.cpp LIBS busride_common)
