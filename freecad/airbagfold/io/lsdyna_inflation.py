"""The keywords that turn the LS-DYNA mesh include into an inflation run of the bag.

A control-volume bag (*AIRBAG_SIMPLE_AIRBAG_MODEL on the bag's part set, no vent) filled
with nitrogen-like gas at a trapezoidal mass-flow rate that delivers `inflator_mass` over
`inflator_time`; airbag self-contact on the same part set; termination, time step and
output controls.  Values are chosen for a driver bag of a few dozen litres in mm, t, s and
converted to the deck's units.
"""
from .fields import REAL, card10, table

# Gas and ambient values in mm, t, s (J/(kg K) = 1e6 mm^2/(s^2 K)).
CV_GAS = 743.0e6          # nitrogen, heat capacity at constant volume
CP_GAS = 1040.0e6         # nitrogen, at constant pressure
AMBIENT_PRESSURE = 0.1    # MPa
AMBIENT_DENSITY = 1.2e-12  # t/mm^3 (1.2 kg/m^3)
AMBIENT_TEMPERATURE = 293.0  # K
FABRIC_FRICTION = 0.2


def mass_flow_curve(options):
    """(time, mass rate) points, mm t s: up in the first tenth, flat, down in the last
    fifth of inflator_time; its integral is inflator_mass."""
    t = options.inflator_time
    peak = options.inflator_mass / (0.85 * t)
    return [(0.0, 0.0), (0.1 * t, peak), (0.8 * t, peak), (t, 0.0),
            (max(options.end_time, 1.01 * t), 0.0)]


def inflation_keywords(numbered, ids):
    o = numbered.options
    curve_id = ids["part_set"]
    end = o.time(o.end_time)
    out = ["$ Inflation set-up: control volume, self-contact, controls",
           "*CONTROL_TERMINATION",
           "$#  endtim    endcyc     dtmin    endeng    endmas",
           card10(end, 0, 0.0, 0.0, 0.0),
           "*CONTROL_TIMESTEP",
           "$#  dtinit    tssfac      isdo    tslimt     dt2ms      lctm     erode     ms1st",
           card10(0.0, 0.9, 0, 0.0, 0.0, 0, 0, 0),
           "*DATABASE_BINARY_D3PLOT",
           "$#      dt      lcdt      beam     npltc    psetid",
           card10(end / 50.0),
           "*DATABASE_GLSTAT", "$#      dt", card10(end / 500.0),
           "*DATABASE_ABSTAT", "$#      dt", card10(end / 500.0),
           "*DEFINE_CURVE",
           "$#    lcid      sidr       sfa       sfo      offa      offo    dattyp",
           card10(curve_id, 0, 1.0, 1.0, 0.0, 0.0, 0),
           "$#                a1                  o1"]
    points = [(o.time(t), o.mass(rate) / o.time(1.0)) for t, rate in mass_flow_curve(o)]
    out += table(REAL[20] * 2, [[p[0] for p in points], [p[1] for p in points]])
    out += ["*AIRBAG_SIMPLE_AIRBAG_MODEL",
            "$#     sid    sidtyp      rbid      vsca      psca      vini       mwd      spsf",
            card10(ids["part_set"], 1, 0, 1.0, 1.0, 0.0, 0.0, 0.0),
            "$#      cv        cp         t      lcid        mu         a        pe        ro",
            card10(o.specific_heat(CV_GAS), o.specific_heat(CP_GAS), o.gas_temperature,
                      curve_id, 0.0, 0.0, o.stress(AMBIENT_PRESSURE),
                      o.mass_density(AMBIENT_DENSITY)),
            "$#     lou      text         a         b        mw      gasc",
            card10(0, AMBIENT_TEMPERATURE, 0.0, 0.0, 0.0, 0.0),
            "*CONTACT_AIRBAG_SINGLE_SURFACE",
            "$#    ssid      msid     sstyp     mstyp    sboxid    mboxid       spr       mpr",
            card10(ids["part_set"], 0, 2, 0, 0, 0, 0, 0),
            "$#      fs        fd        dc        vc       vdc    penchk        bt        dt",
            card10(FABRIC_FRICTION, FABRIC_FRICTION, 0.0, 0.0, 10.0, 0, 0.0, 1.0e20),
            "$#     sfs       sfm       sst       mst      sfst      sfmt       fsf       vsf",
            card10(1.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0)]
    return out
