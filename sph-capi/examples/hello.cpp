// The C ABI in a C++ program: the simulation owned by a small RAII class that turns every
// status into an exception; a case run to its end time and its state hash printed as
// `sph run` prints it. Build and run: sph-capi/examples/run.sh.
// Usage: hello_cpp CASE.toml [KEY=VALUE ...]
#include "sph.h"

#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

void check(SphStatus s) {
  if (s != SPH_OK) throw std::runtime_error(std::string(sph_last_error()));
}

class Simulation {
 public:
  Simulation(const std::string &path, const std::vector<std::string> &sets) {
    std::vector<const char *> argv;
    for (const auto &s : sets) argv.push_back(s.c_str());
    SphSimulation *p = nullptr;
    check(sph_new_from_file(path.c_str(), argv.data(), argv.size(), 1, &p));
    sim_.reset(p);
  }
  void run_to_end() { check(sph_run_to_end(sim_.get())); }
  std::string state_hash() const {
    char h[SPH_STATE_HASH_LEN];
    check(sph_state_hash(sim_.get(), h, sizeof h));
    return h;
  }
  std::vector<double> field(SphField f) const {
    size_t n = 0;
    check(sph_particle_count(sim_.get(), &n));
    std::vector<double> v(n);
    check(sph_field(sim_.get(), f, v.data(), v.size()));
    return v;
  }
  double plate_force() const {
    double f = 0.0;
    check(sph_plate_force(sim_.get(), &f));
    return f;
  }

 private:
  struct Free {
    void operator()(SphSimulation *p) const { sph_free(p); }
  };
  std::unique_ptr<SphSimulation, Free> sim_;
};

}  // namespace

int main(int argc, char **argv) {
  if (argc < 2) {
    std::cerr << "usage: " << argv[0] << " CASE.toml [KEY=VALUE ...]\n";
    return 2;
  }
  try {
    Simulation sim(argv[1], std::vector<std::string>(argv + 2, argv + argc));
    sim.run_to_end();
    auto rho = sim.field(SPH_RHO);
    double mean = 0.0;
    for (double r : rho) mean += r / rho.size();
    std::cout << "particles " << rho.size() << " mean density " << mean << " kg/m^3";
    double f = 0.0;
    if (sph_plate_force(nullptr, &f) != SPH_ERR_NULL) return 1;  // a null handle is refused
    try {
      std::cout << " plate force " << sim.plate_force() << " N/m";
    } catch (const std::runtime_error &) {
      // A case without a plate.
    }
    std::cout << "\nstate-hash: " << sim.state_hash() << "\n";
  } catch (const std::exception &e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
