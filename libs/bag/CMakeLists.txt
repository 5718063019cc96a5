# MCAP recordings as a plain C++ library (no DDS): writer, checking reader, recovery.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
find_package(ZLIB REQUIRED)

add_library(hubot_bag SHARED
  src/compression.cpp
  src/crc32.cpp
  src/mcap_writer.cpp
  src/mcap_reader.cpp)
add_library(hubot::bag ALIAS hubot_bag)
target_include_directories(hubot_bag PUBLIC include)
target_link_libraries(hubot_bag PRIVATE PkgConfig::ZSTD PkgConfig::LZ4 ZLIB::ZLIB hubot_warnings)

if(HUBOT_BUILD_TESTS)
  hubot_test(mcap_test LIBS hubot_bag GTest::gtest_main GTest::gmock LABELS unit threads)
  hubot_test(crc32_test LIBS hubot_bag ZLIB::ZLIB GTest::gtest_main LABELS unit)
  # The official TypeScript MCAP reader and omgidl decoder from npm (the npm_clients fixture).
  hubot_test(official_reader_test LIBS hubot_bag hubot_msgs GTest::gtest_main FIXTURES npm_clients
             DEFINES HUBOT_MCAP_READER_SCRIPT="${HUBOT_NPM_DIR}/read_mcap.mjs")
endif()
