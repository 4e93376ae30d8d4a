// g1_make_templates — placeholder (implementation follows).
int main() { return 0; }
