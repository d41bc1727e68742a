// The translation unit that builds the tests' precompiled header
// (tests/CMakeLists.txt, iwpgpe_test_pch); it defines nothing.
