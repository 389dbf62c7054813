/* The start-up benchmark's reference: a C program that does nothing. */
int main(void) { return 0; }
