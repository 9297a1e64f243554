"""The laboratory's composite-beach cases, as the scripts beside this one fit and predict them."""

STATED_D = 0.218  # m, the still water depth the laboratory states
# per case: G4's position (m from the paddle at rest) and the incident crest's window (s,
# laboratory clock): the span where the record is above 5 % of its crest, widened by about
# 0.8 s on either side
CASES = {"a": (12.64, (269.5, 274.0)), "b": (14.06, (268.5, 271.5)), "c": (14.40, (267.6, 270.2))}
