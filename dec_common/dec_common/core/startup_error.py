"""The one error a node's start-up raises for a problem the user can fix.

Kept free of rclpy, so the functional core (model lookup, parameter checks, speech set-up)
can raise it without importing ROS.
"""


class StartupError(Exception):
    """A node cannot start: bad configuration, a missing model, an unwritable path.

    The message is shown to the user as it is, so it names the parameter or file at fault and
    says how to fix it.
    """
