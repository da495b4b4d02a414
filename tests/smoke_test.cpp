// tests added next
