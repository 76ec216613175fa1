#include "io/solver_trace_csv.hpp"

#include "io/csv_cells.hpp"

namespace rpbc::io {

void SolverTraceCsv::header(const std::vector<std::string>& state_names) {
  state_names_ = state_names;
  out_ << "t_s,step_s,order,limiting_state,limiting_weighted_error,error_test_failures,"
          "nonlinear_convergence_failures,root,stop\n";
}

void SolverTraceCsv::step(const sim::SolverStep& s) {
  const sim::StepDetails& d = s.details;
  line_.clear();
  append_number_cell(line_, s.t);
  line_ += ',';
  append_number_cell(line_, d.step);
  line_ += ',';
  line_ += std::to_string(d.order);
  line_ += ',';
  // No estimate (limiting_state −1): an empty name and value.
  const bool known =
      d.limiting_state >= 0 && d.limiting_state < static_cast<int>(state_names_.size());
  if (known) append_text_cell(line_, state_names_[static_cast<std::size_t>(d.limiting_state)]);
  line_ += ',';
  if (known) append_number_cell(line_, d.limiting_weighted_error);
  line_ += ',';
  line_ += std::to_string(s.error_test_failures);
  line_ += ',';
  line_ += std::to_string(s.nonlinear_convergence_failures);
  line_ += ',';
  line_ += s.root ? '1' : '0';
  line_ += ',';
  line_ += s.stop ? '1' : '0';
  line_ += '\n';
  out_ << line_;
}

}  // namespace rpbc::io
