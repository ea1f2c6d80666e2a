#include <cstdio>
int main() { std::puts("jetsph skeleton"); return 0; }
