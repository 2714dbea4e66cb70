//! veloce-rt-harness: a controller against the plant simulator in a hard periodic loop.
//! Everything lives in the veloce_harness library so that the tests drive the same code.

#include <iostream>

#include <veloce/harness/harness.hpp>

int main(int argc, char** argv) { return veloce::harness::harness_main(argc, argv, std::cout, std::cerr); }
