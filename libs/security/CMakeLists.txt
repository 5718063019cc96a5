# DDS Security's keys and documents as a plain C++ library on OpenSSL (no DDS): the authority,
# identities, governance and permissions, signing, checking. `hubot security` goes on top.
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)

add_library(hubot_security SHARED src/pki.cpp src/keystore.cpp)
add_library(hubot::security ALIAS hubot_security)
target_include_directories(hubot_security PUBLIC include)
target_link_libraries(hubot_security PRIVATE OpenSSL::Crypto hubot_core hubot_warnings)

if(HUBOT_BUILD_TESTS)
  hubot_test(keystore_test LIBS hubot_security GTest::gtest_main LABELS unit)
endif()
