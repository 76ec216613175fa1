#pragma once
// Pareto-front utilities for multi-objective tuning. Every objective is minimised; a point is a
// vector of m objective values with 1 ≤ m ≤ 3 (other sizes, or points of mixed sizes, throw
// std::invalid_argument).
#include <vector>

namespace rpbc::optimize {

// Indices (ascending) of the non-dominated points: a dominates b when a ≤ b in every objective
// and a < b in at least one. Of points equal in every objective only the first is kept (equality
// is by value, so -0.0 and 0.0 are duplicates). Points with a non-finite value (failed
// evaluations) are ignored: they are never in the front and dominate nothing.
std::vector<int> non_dominated(const std::vector<std::vector<double>>& points);

// The exact volume (length, area) of the union of the boxes [p, reference) over the points. A
// point counts only when it is finite and strictly below the reference in every objective; the
// others contribute nothing. The reference must be finite. m = 2 sweeps the points sorted by the
// first objective; m = 3 slices along the third objective, keeping the 2-D staircase of the
// points below the slice in an ordered map (O(n log n)). Dominated points and the order of the
// points do not change the result, not even in its last bit.
double hypervolume(const std::vector<std::vector<double>>& points,
                   const std::vector<double>& reference);

// The knee of a non-empty front (an index into `front`), defined as follows.
//  1. Normalise each objective over the front: f̂_i = (f_i − ideal_i)/(nadir_i − ideal_i), with
//     ideal/nadir the smallest/largest value of objective i; a constant objective gives f̂_i = 0.
//  2. The extreme point of objective i is the point with the smallest f_i (ties: smallest Σ f̂,
//     then lowest index). Take the hyperplane a·f̂ = 1 through the m extreme points; when they do
//     not span one (a singular system) or it has a non-positive or non-finite coefficient, use
//     the plane Σ f̂ = 1 instead.
//  3. Return the point with the largest signed distance (1 − a·f̂)/‖a‖ below the plane, i.e.
//     towards the ideal point (ties: lowest index).
// In 2-D the plane is always Σ f̂ = 1, so the knee is the point of smallest normalised sum (two
// points → index 0). For m = 1 the knee is the point of smallest value. A front of one point
// gives 0. The front must be finite (std::invalid_argument otherwise); it is not checked for
// dominance.
int knee_point(const std::vector<std::vector<double>>& front);

// The simplex-lattice weight design: every w = (k_1, …, k_m)/divisions with non-negative integers
// Σ k_i = divisions, C(divisions + m − 1, m − 1) rows. Rows are in ascending lexicographic order
// of (k_1, …, k_m): m = 2, divisions = 4 gives (0,1), (0.25,0.75), (0.5,0.5), (0.75,0.25), (1,0);
// m = 3 starts (0,0,1), (0,1/d,1−1/d), …. Needs 1 ≤ m ≤ 3 and divisions ≥ 1, with at most 10⁶
// rows (std::invalid_argument otherwise).
std::vector<std::vector<double>> simplex_lattice_weights(int m, int divisions);

// The augmented weighted Chebyshev scalarisation of f:
//   max_i w_i·f̂_i + augmentation·Σ_i f̂_i,  f̂_i = (f_i − ideal_i)/(nadir_i − ideal_i),
// with a range nadir_i − ideal_i of 0 replaced by 1. The augmentation term makes weakly dominated
// points strictly worse than the points that dominate them. Sizes must agree; weights and the
// augmentation must be non-negative, ideal and nadir finite with nadir ≥ ideal
// (std::invalid_argument otherwise). A non-finite f gives a non-finite result.
double chebyshev(const std::vector<double>& f, const std::vector<double>& weights,
                 const std::vector<double>& ideal, const std::vector<double>& nadir,
                 double augmentation = 1e-4);

}  // namespace rpbc::optimize
