"""Code shared by the CSSR4Africa perception nodes."""
