// SPDX-License-Identifier: MIT
#include "tools/cli.h"

int main(int argc, char** argv) { return bp2d::cli_main(argc, argv); }
