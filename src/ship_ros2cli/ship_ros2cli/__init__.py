"""
The daily ``ros2`` verbs for a pip-only install, in ros2cli's spelling and output.

``tools/ros2`` (installed as ``.venv/bin/ros2``) hands every verb but ``run`` to
:func:`ship_ros2cli.cli.main`; one module per verb group, as ros2cli has a package per group
(``verb_topic``, ``verb_node``, ``verb_param``, ``verb_service``, ``verb_lifecycle``,
``verb_bag``), and the node they share (:mod:`ship_ros2cli.graph`). A tool for people at a
terminal: nothing a vessel runs depends on it.

The verbs:

* ``topic list [-t]``, ``topic info [-v] TOPIC``, ``topic echo [--once] TOPIC [TYPE]``,
  ``topic hz TOPIC [--window N]``;
* ``node list``, ``node info NODE``;
* ``param list [NODE]``, ``param get NODE NAME``, ``param set NODE NAME VALUE``,
  ``param dump NODE``;
* ``service list [-t]``, ``service call SERVICE TYPE [VALUES]``;
* ``lifecycle nodes``, ``lifecycle get NODE``, ``lifecycle set NODE TRANSITION``;
* ``bag info BAG`` (our bags and any rosbag2 MCAP bag).

Output follows ros2cli (Jazzy) where a script or a person reads it: the labels of ``param get``,
the YAML of ``topic echo`` (each message then ``---``), the lines of ``topic hz``, the fields of
``bag info``. Differences, on purpose: ``param set`` that the node refuses exits 1 (ros2cli
prints the reason and exits 0); a node, topic or service that is not there exits 1 with
ros2cli's message. What is left out is listed in docs/ros_integration.md.

The graph is read by a node of its own (no daemon): the verbs that list the graph spin until
what they see has not changed for ``--spin-time`` seconds (default 3.5: a new participant may
learn of the others only from their periodic announcements, every 3 s in Fast DDS, measured:
a 1 s wait listed one node of five); those that talk to a node wait until it is in the graph and
its service answers (``--timeout``, default 5 s).
"""
