// Controllers written in Python (python_controller.h): an adaptor from rovbench.Controller's methods
// to rovbench::Controller, and the controller types that build it.
#include <fmt/format.h>

#include <algorithm>
#include <memory>
#include <string>
#include <utility>

#include "convert.h"
#include "python_controller.h"
#include "rovbench/common/errors.h"

namespace rovbench::python {

using namespace pybind11::literals;

namespace {

constexpr const char* kUpdateSignature = "update(self, t, dt, state, reference)";

// A reference that may be dropped on any thread: the library may copy a spec (and with it the
// shared type holding this) and drop the copy on a worker thread or with the GIL released.
class GilObject {
 public:
  explicit GilObject(py::object o) : o_(std::move(o)) {}
  GilObject(const GilObject&) = delete;
  GilObject& operator=(const GilObject&) = delete;
  ~GilObject() {
    if (!Py_IsInitialized()) {
      (void)o_.release();  // the interpreter is gone, and with it the object: nothing to release
      return;
    }
    py::gil_scoped_acquire gil;
    o_ = py::object();
  }
  const py::object& get() const { return o_; }

 private:
  py::object o_;
};

// The full traceback text of a Python exception, as Python would print it. Needs the GIL.
std::string Traceback(const py::error_already_set& e) {
  try {
    const py::object format = py::module_::import("traceback").attr("format_exception");
    const py::object trace = e.trace() ? e.trace() : py::none();
    std::string text;
    for (const py::handle line : format(e.type(), e.value(), trace)) text += line.cast<std::string>();
    while (!text.empty() && text.back() == '\n') text.pop_back();
    return text;
  } catch (const py::error_already_set&) {
    return e.what();  // the traceback module itself failed: pybind11's summary still names the error
  }
}

// Ends a run whose Python code raised `e` (in the handler that caught it): a RunError naming the
// controller, the method and the time, with the traceback. A KeyboardInterrupt stays itself, so that
// Ctrl-C during a run stops the Python program as it would stop a pure-Python loop.
[[noreturn]] void RunFailed(const py::error_already_set& e, const std::string& label, const char* method,
                            double t) {
  if (e.matches(PyExc_KeyboardInterrupt)) throw;
  throw RunError(fmt::format("controller '{}': {}() raised an exception at t = {:.6g} s:\n{}", label, method,
                             t, Traceback(e)));
}

// A short repr for messages (a returned 30001-row array must not flood them).
std::string ShortRepr(const py::handle& o) {
  std::string s;
  try {
    s = py::repr(o).cast<std::string>();
  } catch (const py::error_already_set&) {
    s = "<unprintable>";
  }
  constexpr std::size_t kMax = 80;
  return s.size() > kMax ? s.substr(0, kMax - 3) + "..." : s;
}

std::string TypeName(const py::handle& o) { return Py_TYPE(o.ptr())->tp_name; }

// A str attribute of `o`, or "" (absent, not a str, or raising on access).
std::string StrAttr(const py::handle& o, const char* name) {
  const py::object v = py::getattr(o, name, py::none());
  return py::isinstance<py::str>(v) ? v.cast<std::string>() : std::string();
}

// The instance's methods, looked up once per run rather than once per sample.
struct Bound {
  py::object instance, update, reset, start, reference_class;
};

class PythonController final : public Controller {
 public:
  // Called with the GIL held.
  PythonController(std::unique_ptr<Bound> py, std::string label, ControllerOutput output)
      : py_(std::move(py)), label_(std::move(label)), output_(output) {}
  PythonController(const PythonController&) = delete;
  PythonController& operator=(const PythonController&) = delete;
  ~PythonController() override {
    Stop();
    py::gil_scoped_acquire gil;
    py_.reset();
  }

  std::string name() const override { return label_; }
  ControllerOutput output() const override { return output_; }

  void Reset() override {
    py::gil_scoped_acquire gil;
    if (!py_->reset) return;
    try {
      py_->reset();
    } catch (const py::error_already_set& e) {
      RunFailed(e, label_, "reset", 0.0);
    }
  }

  void Start(const ControllerRunInfo& info) override {
    py::gil_scoped_acquire gil;
    if (py_->start) {
      try {
        py_->start(py::dict("scenario"_a = info.scenario, "control_period_s"_a = info.control_period_s,
                            "thrusters"_a = info.thrusters));
      } catch (const py::error_already_set& e) {
        RunFailed(e, label_, "start", 0.0);
      }
    }
#if !defined(PYBIND11_SIMPLE_GIL_MANAGEMENT)
    // A worker thread unknown to Python gets a fresh thread state at every acquisition, which would
    // cost a creation per sample and give the user's code a new threading.local and contextvars
    // context each time. One extra count keeps this thread's state until Stop, on the same thread.
    gil.inc_ref();
    kept_ = true;
#endif
  }

  void Stop() noexcept override {
#if !defined(PYBIND11_SIMPLE_GIL_MANAGEMENT)
    if (!kept_) return;
    kept_ = false;
    py::gil_scoped_acquire gil;
    gil.dec_ref();
#endif
  }

  Vec6 Update(double t, double dt, const Vec12& x, const Reference& ref) override {
    py::gil_scoped_acquire gil;
    return Vec6(Call(t, dt, x, ref, 6));
  }

  // The harness checks the count against the vehicle's thrusters and names both in its message.
  VecX UpdateCommands(double t, double dt, const Vec12& x, const Reference& ref) override {
    py::gil_scoped_acquire gil;
    return Call(t, dt, x, ref, -1);
  }

 private:
  static py::array_t<double> Array(const double* data, py::ssize_t n) {
    py::array_t<double> a(n);
    std::copy(data, data + n, a.mutable_data());
    return a;
  }

  // update()'s result as numbers; `expected` < 0 takes any count. Non-finite values pass unchanged:
  // the harness rejects them with its own message. Needs the GIL.
  VecX Call(double t, double dt, const Vec12& x, const Reference& ref, Eigen::Index expected) {
    py::object result;
    try {
      const py::object reference = py_->reference_class(
          Array(ref.eta.data(), 6), Array(ref.eta_dot.data(), 6), Array(ref.eta_ddot.data(), 6));
      result = py_->update(t, dt, Array(x.data(), 12), reference);
    } catch (const py::error_already_set& e) {
      RunFailed(e, label_, "update", t);
    }
    const std::string want =
        expected < 0
            ? std::string("a sequence of numbers (the thruster commands [V])")
            : fmt::format("a sequence of {} numbers (the body wrench X Y Z K M N [N, N m])", expected);
    auto fail = [&](const std::string& got) {
      return RunError(fmt::format("controller '{}': update() at t = {:.6g} s returned {}; expected {}",
                                  label_, t, got, want));
    };
    using Float64Vector = py::array_t<double, py::array::c_style>;
    if (py::isinstance<Float64Vector>(result)) {
      const auto a = py::reinterpret_borrow<Float64Vector>(result);
      if (a.ndim() == 1) {
        if (expected >= 0 && a.shape(0) != expected) throw fail(fmt::format("{} values", a.shape(0)));
        return Eigen::Map<const VecX>(a.data(), a.shape(0));
      }
    }
    if (py::isinstance<py::str>(result) || py::isinstance<py::bytes>(result) ||
        !PySequence_Check(result.ptr()))
      throw fail(fmt::format("{} (a {})", ShortRepr(result), TypeName(result)));
    const py::ssize_t len = PySequence_Size(result.ptr());
    if (len < 0) {
      PyErr_Clear();
      throw fail(fmt::format("{} (a {} without a length)", ShortRepr(result), TypeName(result)));
    }
    if (expected >= 0 && len != expected) throw fail(fmt::format("{} values", len));
    VecX v(len);
    for (py::ssize_t i = 0; i < len; ++i) {
      const auto item = py::reinterpret_steal<py::object>(PySequence_GetItem(result.ptr(), i));
      const double d = item ? PyFloat_AsDouble(item.ptr()) : -1.0;
      if (!item || (d == -1.0 && PyErr_Occurred())) {
        PyErr_Clear();
        throw fail(fmt::format("{} at index {}, which is not a number",
                               item ? ShortRepr(item) : std::string("an unreadable item"), i));
      }
      v(i) = d;
    }
    return v;
  }

  std::unique_ptr<Bound> py_;
  std::string label_;
  ControllerOutput output_;
  bool kept_ = false;  // Start took the extra count on this thread's Python state
};

// The adaptor for `instance`, checked; `what` names it in messages ("class X", "X"). Needs the GIL.
std::unique_ptr<Controller> Adopt(const py::object& instance, const std::string& label,
                                  const std::string& what) {
  auto b = std::make_unique<Bound>();
  b->instance = instance;
  b->update = py::getattr(instance, "update", py::none());
  if (!PyCallable_Check(b->update.ptr()))
    throw InputError(fmt::format("controller {} lacks {}", what, kUpdateSignature));
  const py::object out = py::getattr(instance, "output", py::str("wrench"));
  const std::string o = py::isinstance<py::str>(out) ? out.cast<std::string>() : std::string();
  if (o != "wrench" && o != "commands") {
    throw InputError(
        fmt::format("controller {}: output must be 'wrench' or 'commands', got {}", what, ShortRepr(out)));
  }
  // reset and start are optional: a class that does not derive from rovbench.Controller may lack them.
  for (auto [name, slot] : {std::pair{"reset", &b->reset}, std::pair{"start", &b->start}}) {
    py::object m = py::getattr(instance, name, py::none());
    if (PyCallable_Check(m.ptr())) *slot = std::move(m);
  }
  b->reference_class = py::module_::import("rovbench.controller").attr("Reference");
  return std::make_unique<PythonController>(
      std::move(b), label, o == "commands" ? ControllerOutput::Commands : ControllerOutput::Wrench);
}

std::string Origin(const py::handle& o) {
  const std::string module = StrAttr(o, "__module__");
  const std::string name = StrAttr(o, "__qualname__");
  return fmt::format("Python {}", module.empty() ? name : module + "." + name);
}

std::shared_ptr<ControllerType> BaseType(const py::handle& o, std::string label) {
  auto type = std::make_shared<ControllerType>();
  type->name = std::move(label);
  type->origin = Origin(o);
  return type;
}

}  // namespace

std::shared_ptr<const ControllerType> PythonControllerType(py::object cls_or_factory, std::string label) {
  const bool is_class = PyType_Check(cls_or_factory.ptr()) != 0;
  const std::string factory_name = StrAttr(cls_or_factory, "__name__");
  auto type = BaseType(cls_or_factory, label);
  auto factory = std::make_shared<GilObject>(std::move(cls_or_factory));
  type->make = [factory, label, is_class, factory_name](const ControllerSpec&,
                                                        const Model&) -> std::unique_ptr<Controller> {
    py::gil_scoped_acquire gil;
    const std::string what = is_class ? "class " + factory_name : "factory " + factory_name;
    py::object instance;
    try {
      instance = factory->get()();
    } catch (const py::error_already_set& e) {
      throw InputError(fmt::format("controller {} could not be made:\n{}", what, Traceback(e)));
    }
    if (is_class) return Adopt(instance, label, what);
    return Adopt(instance, label, fmt::format("{} (made by {})", ShortRepr(instance), what));
  };
  return type;
}

std::shared_ptr<const ControllerType> PythonControllerInstanceType(py::object instance, std::string label) {
  auto type = BaseType(py::type::handle_of(instance), label);
  auto held = std::make_shared<GilObject>(std::move(instance));
  type->make = [held, label](const ControllerSpec&, const Model&) -> std::unique_ptr<Controller> {
    py::gil_scoped_acquire gil;
    return Adopt(held->get(), label, label);
  };
  return type;
}

ControllerSpec PythonControllerSpec(const py::object& arg, const std::string& label, bool instances_allowed,
                                    const std::string& what) {
  std::string name = label;
  std::shared_ptr<const ControllerType> type;
  if (PyType_Check(arg.ptr())) {
    // rovbench.Controller's `name` reads as the class's name unless the class sets its own.
    if (name.empty()) name = StrAttr(arg, "name");
    if (name.empty()) name = StrAttr(arg, "__name__");
    type = PythonControllerType(arg, name);
  } else if (py::hasattr(arg, "update")) {
    const std::string cls = StrAttr(py::type::handle_of(arg), "__name__");
    if (!instances_allowed) {
      throw InputError(fmt::format(
          "{}: pass the class {} (or a factory), not an instance of it: every run needs a fresh controller",
          what, cls));
    }
    if (name.empty()) name = StrAttr(arg, "name");
    if (name.empty()) name = cls;
    type = PythonControllerInstanceType(arg, name);
  } else if (PyCallable_Check(arg.ptr())) {
    // A functools.partial has no __name__ but takes attributes: `name` labels it.
    if (name.empty()) name = StrAttr(arg, "name");
    if (name.empty()) name = StrAttr(arg, "__name__");
    if (name.empty()) name = StrAttr(py::type::handle_of(arg), "__name__");
    type = PythonControllerType(arg, name);
  } else {
    throw py::type_error(fmt::format(
        "{}: expected a controller name, a rovbench.Controller subclass or instance, or a factory taking no "
        "arguments; got {} (a {})",
        what, ShortRepr(arg), TypeName(arg)));
  }
  ControllerSpec spec;
  spec.type = name;
  spec.label = name;
  spec.custom = std::move(type);
  return spec;
}

}  // namespace rovbench::python
