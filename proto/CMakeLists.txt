# proto: filled in below
