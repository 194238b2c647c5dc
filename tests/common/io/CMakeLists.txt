# Tests mirror common/io.
ubsrl_test(common_io_atomic_file_test SOURCES atomic_file_test.cc DEPS ubsrl_io)
ubsrl_test(common_io_framed_file_test SOURCES framed_file_test.cc DEPS ubsrl_io)
ubsrl_test(common_io_xml_escape_test SOURCES xml_escape_test.cc DEPS ubsrl_io)
