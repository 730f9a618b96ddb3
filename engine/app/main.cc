#include "engine/app/cli.h"

int main(int argc, char** argv) { return tvsim::tvsim_main(argc, argv); }
