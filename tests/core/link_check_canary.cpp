// Deliberately allocates: the link check must flag this archive.
int* iwpgpe_link_check_canary();
int* iwpgpe_link_check_canary() { return new int(42); }
