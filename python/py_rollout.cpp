// soadyn.rollout: B trajectories with the control law of
// parallel/control_law.hpp (controls= feed-forward, pd= references and gains,
// together), or a callback; results written into fresh arrays or, with out=,
// into the caller's (checked before any work).
#include <pybind11/stl.h>

#include <Python.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/error.hpp"
#include "core/text.hpp"
#include "parallel/rollout.hpp"
#include "python/py_derivatives.hpp"
#include "python/py_model.hpp"

namespace soadyn::python {

namespace {

// The most steps of a rollout, as the CLI's --steps (docs/python.md): the
// core counts steps in int, and 10^9 steps are hours at any batch.
constexpr long long kMaxSteps = 1'000'000'000;

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) s += (d ? ", " : "") + std::to_string(a.shape(d));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// A real-valued array argument as C-ordered float64 (converted once).
Array real_array(py::handle h, const std::string& name) {
  const py::array a = py::array::ensure(h);
  if (!a) throw InputError(name + " must be an array of numbers");
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw InputError(name + " must be real numbers, got dtype " + std::string(py::str(a.dtype())));
  return to_array(a);
}

// The control law's arrays, kept alive for the rollout, and T when a
// (B, T, n) signal fixes it.
struct LawArrays {
  std::vector<Array> keep;
  std::optional<int> steps;
  std::string steps_from;

  // n = nq or nv; `per_step` whether (B, T, n) is allowed (signals, not gains).
  Signal signal(py::handle h, const std::string& name, int batch, int n, const char* n_name,
                bool per_step) {
    const Array a = real_array(h, name);
    keep.push_back(a);
    const std::string N = std::to_string(n), Bs = std::to_string(batch);
    Signal s{a.data()};
    if (a.ndim() == 1 && a.shape(0) == n) {
      s.shape = Signal::Shape::kOnce;
    } else if (a.ndim() == 2 && a.shape(0) == batch && a.shape(1) == n) {
      s.shape = Signal::Shape::kPerSample;
    } else if (per_step && a.ndim() == 3 && a.shape(0) == batch && a.shape(2) == n) {
      s.shape = Signal::Shape::kPerSampleStep;
      if (a.shape(1) > kMaxSteps)
        throw InputError(name + " has T = " + std::to_string(a.shape(1)) +
                         " steps, more than the limit of " + std::to_string(kMaxSteps));
      const int T = static_cast<int>(a.shape(1));
      if (steps && *steps != T)
        throw InputError(name + " has T = " + std::to_string(T) + " steps, but " + steps_from +
                         " has " + std::to_string(*steps));
      steps = T;
      steps_from = name;
    } else {
      throw InputError(name + " has shape " + shape_text(a) + ", expected (" + n_name + ",) = (" +
                       N + ",), (B, " + n_name + ") = (" + Bs + ", " + N + ")" +
                       (per_step
                            ? " or (B, T, " + std::string(n_name) + ") = (" + Bs + ", T, " + N + ")"
                            : std::string()));
    }
    return s;
  }
};

// Runs a rollout on a worker thread while this (the Python main) thread
// waits with the GIL released and, every 20 ms, takes it briefly to run
// PyErr_CheckSignals: a raised KeyboardInterrupt (or whatever a handler
// raised) cancels the rollout at its next step and is re-raised here.
RolloutRun run_interruptibly(RolloutOptions& o, const std::function<RolloutRun()>& work) {
  std::atomic<bool> cancel{false};
  o.cancel = &cancel;
  RolloutRun run;
  std::exception_ptr error;
  {
    py::gil_scoped_release release;
    std::mutex mutex;
    std::condition_variable finished;
    bool done = false;
    std::thread worker([&] {
      try {
        run = work();
      } catch (...) {
        error = std::current_exception();
      }
      const std::lock_guard<std::mutex> lock(mutex);
      done = true;
      finished.notify_one();
    });
    std::unique_lock<std::mutex> lock(mutex);
    while (!finished.wait_for(lock, std::chrono::milliseconds(20), [&] { return done; })) {
      lock.unlock();
      {
        py::gil_scoped_acquire gil;
        if (PyErr_CheckSignals() != 0) cancel.store(true);
      }
      lock.lock();
    }
    lock.unlock();
    worker.join();
  }
  if (PyErr_Occurred()) throw py::error_already_set();  // the signal handler's exception
  if (error) std::rethrow_exception(error);
  return run;
}

// R = recorded_steps(o).size() without building the list (⌈T/k⌉, one for
// k = 0), so that the results are checked before 10^9 steps are listed; a
// negative k is refused by rollout() before any work.
py::ssize_t record_count(const RolloutOptions& o) {
  return o.record_every > 0 ? (py::ssize_t{o.steps} + o.record_every - 1) / o.record_every : 1;
}

// The result arrays: fresh ones, or out= (a previous result or one built to
// the same shapes and dtypes) checked whole before any work.
py::dict result_arrays(py::object out, int B, py::ssize_t R, int nq, int nv, int F) {
  using Shape = std::vector<py::ssize_t>;
  struct Field {
    const char* key;
    Shape shape;
    bool real;  // float64, else int32
  };
  std::vector<Field> fields = {{"q", {B, R, nq}, true},          {"v", {B, R, nv}, true},
                               {"failure", {B}, false},          {"failed_step", {B}, false},
                               {"limit_violations", {B}, false}, {"saturated_steps", {B}, false}};
  if (F > 0) {
    fields.push_back({"frames", {B, R, F, 7}, true});
    fields.push_back({"frame_velocities", {B, R, F, 6}, true});
  }
  auto text = [](const Shape& shape) {
    std::string s = "(";
    for (std::size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
    return s + (shape.size() == 1 ? ",)" : ")");
  };
  if (out.is_none()) {
    for (const Field& f : fields)
      check_fits(f.shape, f.real ? sizeof(double) : sizeof(std::int32_t),
                 std::string("the result '") + f.key + "'");
    py::dict d;
    for (const Field& f : fields)
      d[f.key] = f.real ? py::array(py::array_t<double>(f.shape))
                        : py::array(py::array_t<std::int32_t>(f.shape));
    return d;
  }
  if (!py::isinstance<py::dict>(out))
    throw InputError("out must be the dict a previous rollout returned (or one with its keys)");
  const py::dict d = out.cast<py::dict>();
  for (const Field& f : fields) {
    const std::string name = std::string("out['") + f.key + "']";
    if (!d.contains(f.key)) throw InputError("out has no key '" + std::string(f.key) + "'");
    const py::handle h = d[f.key];
    if (!py::isinstance<py::array>(h)) throw InputError(name + " must be a numpy array");
    const py::array a = py::reinterpret_borrow<py::array>(h);
    const py::dtype want = f.real ? py::dtype::of<double>() : py::dtype::of<std::int32_t>();
    if (!a.dtype().is(want) && !a.dtype().equal(want))
      throw InputError(name + " has dtype " + std::string(py::str(a.dtype())) + ", expected " +
                       (f.real ? "float64" : "int32"));
    const Shape shape(a.shape(), a.shape() + a.ndim());
    if (shape != f.shape)
      throw InputError(name + " has shape " + text(shape) + ", expected " + text(f.shape));
    if (!(a.flags() & py::array::c_style)) throw InputError(name + " must be C-contiguous");
    if (!a.writeable()) throw InputError(name + " is read-only");
  }
  return d;
}

py::dict rollout_py(const PyModel& model, const Array& q0, const Array& v0, py::object controls,
                    double dt, py::object steps, const std::string& integrator, int record_every,
                    const std::string& precision, int threads, py::object callback,
                    std::vector<std::string> frames, py::object pd, bool effort_limit,
                    const std::string& joint_limits, py::object out, bool derivatives) {
  const Chain<double>& m = model.chain;
  const auto bq = batch_of(q0, m.nq(), "q0"), bv = batch_of(v0, m.nv(), "v0");
  const int B = int_batch(common_batch({bq, bv}, "q0 and v0"), "q0 and v0");
  RolloutOptions o;
  o.dt = dt;
  o.integrator = parse_integrator(integrator);
  if (precision != "f64" && precision != "f32")
    throw InputError("precision must be 'f64' or 'f32', got " + quote(precision));
  o.precision = precision == "f32" ? Precision::kF32 : Precision::kF64;
  o.parallel = threads_option(threads);
  o.record_every = record_every;
  o.joint_limits = parse_joint_limit_mode(joint_limits);
  for (const std::string& f : frames) {
    const int i = m.find_frame(f);
    if (i < 0) throw InputError("model " + quote(m.name()) + " has no link or frame " + quote(f));
    o.record_frames.push_back(i);
  }
  Controls c;
  c.law.effort_limit = effort_limit;
  LawArrays arrays;
  if (!controls.is_none()) {
    const Array u = real_array(controls, "controls");
    if (u.ndim() != 3 || u.shape(0) != B || u.shape(2) != m.nv())
      throw InputError("controls must have shape (B, T, nv) = (" + std::to_string(B) + ", T, " +
                       std::to_string(m.nv()) + "), got " + shape_text(u));
    c.law.u_ff = arrays.signal(u, "controls", B, m.nv(), "nv", true);
  }
  if (!pd.is_none()) {
    if (!py::isinstance<py::dict>(pd))
      throw InputError("pd must be a dict with keys q_ref, v_ref, kp, kd, gravity_compensation");
    const py::dict d = pd.cast<py::dict>();
    for (auto item : d) {
      const std::string key = py::str(item.first);
      if (key != "q_ref" && key != "v_ref" && key != "kp" && key != "kd" &&
          key != "gravity_compensation")
        throw InputError("pd has an unknown key " + quote(key) +
                         " (expected q_ref, v_ref, kp, kd, gravity_compensation)");
    }
    if (d.contains("kp") && !d.contains("q_ref"))
      throw InputError("pd needs the key 'q_ref' when it has kp");
    auto get = [&](const char* key, int n, const char* n_name, bool per_step, Signal& signal) {
      if (d.contains(key) && !d[key].is_none())
        signal = arrays.signal(d[key], std::string("pd['") + key + "']", B, n, n_name, per_step);
    };
    get("q_ref", m.nq(), "nq", true, c.law.q_ref);
    get("v_ref", m.nv(), "nv", true, c.law.v_ref);
    get("kp", m.nv(), "nv", false, c.law.kp);
    get("kd", m.nv(), "nv", false, c.law.kd);
    c.law.gravity_compensation =
        !d.contains("gravity_compensation") || d["gravity_compensation"].cast<bool>();
  }
  const std::optional<long long> given_steps =
      steps.is_none() ? std::nullopt : std::optional(integer_arg(steps, "steps", 1, kMaxSteps));
  if (arrays.steps) {
    if (given_steps && *given_steps != *arrays.steps)
      throw InputError(
          "steps = " + std::to_string(*given_steps) + " disagrees with " +
          (arrays.steps_from == "controls" ? std::string("controls'") : arrays.steps_from + "'s") +
          " T = " + std::to_string(*arrays.steps));
    o.steps = *arrays.steps;
  } else {
    if (!given_steps) throw InputError("give steps= (or controls of shape (B, T, nv))");
    o.steps = static_cast<int>(*given_steps);
  }
  if (!callback.is_none()) {
    if (c.law.u_ff.given())
      throw InputError(
          "give controls or callback, not both (the callback's tau is the "
          "feed-forward; pd may be added to either)");
    py::function fn = callback.cast<py::function>();
    // q and v are fresh copies the callback may keep; tau is its own array,
    // copied into the rollout after the call.
    c.callback = [fn](const BatchView& view) {
      py::gil_scoped_acquire acquire;
      const py::ssize_t b = view.batch, nq = view.nq, nv = view.nv;
      Array q({b, nq}), v({b, nv}), tau({b, nv});
      std::copy_n(view.q, b * nq, q.mutable_data());
      std::copy_n(view.v, b * nv, v.mutable_data());
      std::fill_n(tau.mutable_data(), b * nv, 0.0);
      fn(view.step, view.time, q, v, tau);
      std::copy_n(tau.data(), b * nv, view.tau);
    };
  }
  if (derivatives) {
    check_rollout_derivatives(o, c);  // python/py_derivatives.hpp
    check_fits({B, o.steps, 2 * m.nv(), 2 * m.nv()}, sizeof(double), "the result 'A'");
  }
  py::dict d =
      result_arrays(out, B, record_count(o), m.nq(), m.nv(), static_cast<int>(frames.size()));
  auto real = [&](const char* key) {
    return static_cast<double*>(py::array(d[key]).mutable_data());
  };
  auto codes = [&](const char* key) {
    return static_cast<std::int32_t*>(py::array(d[key]).mutable_data());
  };
  const RolloutBuffers buffers{real("q"),
                               real("v"),
                               frames.empty() ? nullptr : real("frames"),
                               codes("failure"),
                               codes("failed_step"),
                               codes("limit_violations"),
                               codes("saturated_steps"),
                               frames.empty() ? nullptr : real("frame_velocities")};
  const RolloutRun run =
      run_interruptibly(o, [&] { return rollout(m, B, q0.data(), v0.data(), c, o, buffers); });
  d["steps"] = recorded_steps(o);
  d["seconds"] = run.seconds;
  d["engine"] = std::string(run.engine);
  if (derivatives) {
    // the records and flags add_rollout_derivatives reads, as a RolloutResult
    RolloutResult r;
    r.batch = B;
    r.records = o.steps;
    const double *q = real("q"), *v = real("v");
    r.q.assign(q, q + std::size_t(B) * std::size_t(o.steps) * std::size_t(m.nq()));
    r.v.assign(v, v + std::size_t(B) * std::size_t(o.steps) * std::size_t(m.nv()));
    r.failed_step.assign(codes("failed_step"), codes("failed_step") + B);
    add_rollout_derivatives(d, m, q0.data(), v0.data(), c, r, o);
  }
  return d;
}

}  // namespace

void bind_rollout(py::module_& m) {
  m.def("rollout", &rollout_py, py::arg("model"), py::arg("q0"), py::arg("v0"),
        py::arg("controls") = py::none(), py::arg("dt") = 1e-3, py::arg("steps") = py::none(),
        py::arg("integrator") = "semi-implicit", py::arg("record_every") = 1,
        py::arg("precision") = "f64", py::arg("threads") = 1, py::arg("callback") = py::none(),
        py::arg("frames") = std::vector<std::string>{}, py::arg("pd") = py::none(),
        py::arg("effort_limit") = true, py::arg("joint_limits") = "ignore",
        py::arg("out") = py::none(), py::arg("derivatives") = false,
        "Batch rollout with tau = sat(controls + kp*(q_ref - q) + kd*(v_ref - v) + g(q)) - d*v "
        "per step (docs/python.md). controls: (B, T, nv) feed-forward torques; "
        "pd=dict(q_ref=, v_ref=, kp=, kd=, gravity_compensation=True): references (n,), (B, n) "
        "or (B, T, n), gains (nv,) or (B, nv); callback(step, t, q, v, tau) fills tau (B, nv) in "
        "place (instead of controls). effort_limit clips to the model's effort limits; "
        "joint_limits 'ignore' or 'clamp'. Returns a dict with q (B, R, nq), v (B, R, nv), "
        "steps (R), failure, failed_step, limit_violations, saturated_steps (B), seconds, engine "
        "(and, when frames= names links, frames (B, R, F, 7): position and unit quaternion (w, x, "
        "y, z), w >= 0, in the base frame; frame_velocities (B, R, F, 6): [omega; v] in the "
        "frame's own axes, v of its origin); R = ceil(T / record_every), or 1 "
        "when record_every = 0. out=: a previous result (or a dict of arrays of those shapes, "
        "float64 and int32) written in place and returned. derivatives=True (controls only, "
        "record_every=1) adds A (B, T, 2nv, 2nv) and B (B, T, 2nv, nv), each step's "
        "linearisation dx' = A dx + B dtau (tangent space), and derivatives_failure (B, T) uint8.");
}

}  // namespace soadyn::python
