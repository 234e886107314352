find_package(OpenSSL REQUIRED)
amc_add_test(NAME test_security SOURCES security_test.cpp LIBS amc_security amc_dds OpenSSL::Crypto)
