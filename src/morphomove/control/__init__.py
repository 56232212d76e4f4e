"""Control: the walk controllers (MPC, open loop) and flight control, behind the roles of
:mod:`morphomove.control.base`.

Importing the package registers the built-in controllers: walk controllers ``mpc`` and
``open-loop``, flight controller ``cascaded``.
"""

from morphomove.control import flight, mpc_walker, open_loop

__all__ = ["flight", "mpc_walker", "open_loop"]
