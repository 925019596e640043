// What two OpenMP threads can give on this machine, without YADE: the ceiling for the -j2 / -j1 speed-up.
//
//   build/omp_ceiling [MiB]      (built by CMake; scripts/bench_law.py --ceiling runs it)
//
// Three kernels, each with a fixed total amount of work split over the threads, timed at 1 and 2 threads
// (best of 5); the printed speed-up is time(1 thread) / time(2 threads):
//   compute - independent multiply-add chains in registers: no memory traffic (the cores themselves);
//   stream  - sum of a large array read in order (memory bandwidth);
//   gather  - sum of a large array read at random indices (memory latency: what InteractionLoop does when it
//             follows an interaction to its two bodies, their states and its geometry and physics).
// The array is larger than the caches (default 256 MiB) so that stream and gather reach main memory.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

namespace {

double seconds() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

template <class Kernel> double best(int threads, Kernel k)
{
	double b = 1e30;
	for (int rep = 0; rep < 5; rep++) {
		const double t0 = seconds();
		k(threads);
		b = std::min(b, seconds() - t0);
	}
	return b;
}

volatile double sink; // keeps the results alive

} // namespace

int main(int argc, char** argv)
{
	const long mib = argc > 1 ? std::atol(argv[1]) : 256;
	if (mib <= 0) {
		std::fprintf(stderr, "omp_ceiling: the array size must be a positive number of MiB, got '%s'\n", argv[1]);
		return 2;
	}
	const size_t             n = size_t(mib) * 1024 * 1024 / sizeof(double);
	std::vector<double>      a(n);
	std::vector<uint32_t>    idx(n);
	std::mt19937             rng(1);
	for (size_t i = 0; i < n; i++) {
		a[i]   = double(i % 1000) * 1e-3;
		idx[i] = uint32_t(rng() % n);
	}
	auto compute = [](int threads) {
		double s = 0;
#pragma omp parallel for num_threads(threads) reduction(+ : s) schedule(static)
		for (int chain = 0; chain < 64; chain++) {
			double x = 1.0 + chain * 1e-9, y = 0.5, z = 0.25, w = 0.125;
			for (int i = 0; i < 20000000; i++) { // four independent chains per iteration
				x = x * 0.999999 + 1e-7;
				y = y * 0.999999 + 1e-7;
				z = z * 0.999999 + 1e-7;
				w = w * 0.999999 + 1e-7;
			}
			s += x + y + z + w;
		}
		sink = s;
	};
	auto stream = [&](int threads) {
		double s = 0;
#pragma omp parallel for num_threads(threads) reduction(+ : s) schedule(static)
		for (size_t i = 0; i < n; i++)
			s += a[i];
		sink = s;
	};
	auto gather = [&](int threads) {
		double s = 0;
#pragma omp parallel for num_threads(threads) reduction(+ : s) schedule(static)
		for (size_t i = 0; i < n; i++)
			s += a[idx[i]];
		sink = s;
	};
	std::printf("{\"array_MiB\": %ld, \"max_threads\": %d", mib, omp_get_max_threads());
	const char* names[] = { "compute", "stream", "gather" };
	const double t[3][2] = { { best(1, compute), best(2, compute) }, { best(1, stream), best(2, stream) }, { best(1, gather), best(2, gather) } };
	for (int k = 0; k < 3; k++)
		std::printf(", \"%s\": {\"s_1\": %.4f, \"s_2\": %.4f, \"speedup\": %.3f}", names[k], t[k][0], t[k][1], t[k][0] / t[k][1]);
	std::printf("}\n");
	return 0;
}
