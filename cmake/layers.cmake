# The layers of src/, lowest first. A directory may include its own headers and those of
# its layer or any layer below; never one above. (core: plain data and maths; box, flow:
# the cell and the imposed flow; neighbours; state: particles, contacts, snapshots; the
# pair laws, the explicit integrator and the packing; observables; the inertialess
# solver; the configuration and its derived numbers; files; the run; sweeps; the
# command line.)
set(RHEODEM_LAYERS
  "core"
  "box flow"
  "neighbours"
  "state"
  "forces integrate init"
  "observables"
  "overdamped"
  "config"
  "io"
  "sim"
  "sweep"
  "app")
