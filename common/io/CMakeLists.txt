# Files written by replacement (atomic_file), checked frames around payloads (framed_file), and
# text escaped for the SVG files (xml_escape).
ubsrl_library(ubsrl_io
  SOURCES atomic_file.cc crc32.cc framed_file.cc xml_escape.cc
  DEPS ubsrl_common absl::status absl::statusor absl::str_format absl::strings)
target_link_libraries(ubsrl_io PRIVATE ZLIB::ZLIB)
