// SPDX-License-Identifier: MIT
#include "app/cli.h"

int main(int argc, char** argv) { return bp2d::cli_main(argc, argv); }
