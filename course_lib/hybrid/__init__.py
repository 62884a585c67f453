"""Hybrid policy-value methods of thesis section 3.2: Jaakkola, VAPS, Sutton's compatible approximation,
Kimura's and Konda's actor-critics, and PEGASUS."""
