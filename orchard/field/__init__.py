"""When the harvest does not go to plan: field events, simulated execution, continuation plans.

- :mod:`orchard.field.events`: the JSON Lines event format (read with line-numbered
  errors, write);
- :mod:`orchard.field.simulate`: seeded stochastic execution of a written plan;
- :mod:`orchard.field.state`: what is done and where each robot is at time T;
- :mod:`orchard.field.kept`: tree plans read back from a written plan;
- :mod:`orchard.field.replan`: the continuation plan from T;
- :mod:`orchard.field.run`: ``orchard simulate`` and ``orchard replan`` as library calls.
"""
