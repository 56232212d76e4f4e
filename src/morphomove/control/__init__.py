"""Control: the walk controllers (MPC, open loop) and flight control, behind the roles of
:mod:`morphomove.control.base`.

The built-in controllers (walk controllers ``mpc`` and ``open-loop``, flight controllers
``cascaded`` and ``mpc``) are registered in :mod:`morphomove.control.base` by module name and
imported when first built, so importing this package imports none of them.
"""
