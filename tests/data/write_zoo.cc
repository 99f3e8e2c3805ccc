// bigrasp_write_zoo DIR: writes the generated robot zoo (tests/data/robot_zoo.h) into DIR, one
// `<name>.urdf` (and `<name>.srdf`) per robot, and prints "name urdf [srdf]" per line. Used by the
// robots benchmark page (bench/robots) and by hand; the tests include the header directly.
#include <cstdio>
#include <exception>

#include "data/robot_zoo.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: bigrasp_write_zoo DIR\n");
    return 2;
  }
  try {
    for (bigrasp::testing::ZooRobot r : bigrasp::testing::AllZooRobots()) {
      const bigrasp::testing::ZooFiles f = bigrasp::testing::WriteZooRobot(argv[1], r);
      std::printf("%s %s%s%s\n", bigrasp::testing::ZooRobotName(r), f.urdf.c_str(), f.srdf.empty() ? "" : " ",
                  f.srdf.c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bigrasp_write_zoo: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
