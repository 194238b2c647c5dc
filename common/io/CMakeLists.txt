# Files written by replacement (atomic_file) and checked frames around payloads (framed_file).
ubsrl_library(ubsrl_io
  SOURCES atomic_file.cc crc32.cc framed_file.cc
  DEPS ubsrl_common absl::status absl::statusor absl::str_format absl::strings)
target_link_libraries(ubsrl_io PRIVATE ZLIB::ZLIB)
