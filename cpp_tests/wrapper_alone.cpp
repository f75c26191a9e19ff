// The installed deepcut.hpp on its own, compiled as C++17 with warnings as errors.
#include <deepcut.hpp>

int main() { return deepcut::version().empty() ? 1 : 0; }
