"""FMI 3.0 and 2.0 co-simulation FMUs of the fixed-step plants, no Python inside.

    >>> from bikemodels.braking import BrakingModel
    >>> BrakingModel.for_rider("test_rider", grip="good").export_fmu("plant.fmu", speed=20 / 3.6)
    >>> from bikemodels.whipple import Whipple
    >>> Whipple().with_crowns(rear=0.3).export_fmu("bike.fmu", fmi_version=2, speed=5.0)

or ``bikemodels export-fmu braking|whipple ... -o FILE``. One ``doStep(h)`` is
one call of the plant's fixed step (``bm_fixed_step``, as ``Plant.step``:
ROS2 with its step control, the inputs held over the step); any positive
``h`` is accepted. The start state is solved here at export (scipy) and
carried in the FMU; parameters it depends on are fixed at export
(``structural.py``), the others can be tuned at any time.

The binary (c/: the FMI entry points over the model-generic wrapper
fmu_plant.c, the fixed-step machinery of bikemodels._native and the model's
generated C) is compiled once at install by setup.py, one per model, and
depends on libc and libm only; the FMU's ``sources/`` rebuild it.

Modules: ``braking`` and ``whipple`` (what each model's FMU carries),
``plant`` (that description, model independent), ``structural``,
``description`` (modelDescription.xml, buildDescription.xml), ``resources``
(resources/plant.txt, read by the C), ``units``, ``binding`` (the model's C
binding), ``export`` (the archive), ``cli``.
"""
