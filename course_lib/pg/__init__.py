"""Policy-gradient methods of the thesis, chapter 3: exact quantities and learners."""
